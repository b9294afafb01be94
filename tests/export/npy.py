"""Minimal .npy reader (stdlib only): little-endian f4/f8/u1/u4/i4, C order."""
import ast, struct
from array import array

_CODES = {"<f4": "f", "<f8": "d", "|u1": "B", "<u4": "I", "<i4": "i"}


def load(path):
    """Returns (flat array, shape)."""
    data = open(path, "rb").read()
    assert data[:6] == b"\x93NUMPY", f"{path}: not a .npy file"
    major = data[6]
    if major == 1:
        (hlen,) = struct.unpack_from("<H", data, 8)
        off = 10
    else:
        (hlen,) = struct.unpack_from("<I", data, 8)
        off = 12
    header = ast.literal_eval(data[off:off + hlen].decode("latin1"))
    assert not header["fortran_order"], f"{path}: Fortran order"
    code = _CODES[header["descr"]]
    out = array(code)
    out.frombytes(data[off + hlen:])
    n = 1
    for s in header["shape"]:
        n *= s
    assert len(out) == n, f"{path}: {len(out)} values for shape {header['shape']}"
    return out, header["shape"]
