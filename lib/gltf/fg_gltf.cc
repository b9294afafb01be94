// fg_gltf.cc — the one C++ file: tinygltf behind the C interface of
// fg_gltf.h.  No exception or C++ type crosses that interface.
#include "fg_gltf.h"

#include <cjson/cJSON.h>
#include <facegraph/fg_file.h>
#include <facegraph/plugin.h>
#include <tiny_gltf.h>  // implementation lives in libtinygltf.so
#include <climits>
#include <sys/uio.h>
#include <unistd.h>

extern "C" {
#include <fg_files.h>  // a C header without C++ guards
}

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace {

struct Fail {
    int code;
    std::string msg;
};

[[noreturn]] void fail(int code, const char *fmt, ...) {
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    throw Fail{code, buf};
}

// Images are never needed for geometry; skipping them also avoids decoding
// attacker-sized textures.
bool skip_image(tinygltf::Image *, const int, std::string *, std::string *, int, int,
                const unsigned char *, int, void *) {
    return true;
}

// Column-major 4×4 like glTF.
struct Mat4 {
    double m[16];
};

Mat4 identity() {
    Mat4 r{};
    r.m[0] = r.m[5] = r.m[10] = r.m[15] = 1;
    return r;
}

Mat4 mul(const Mat4 &a, const Mat4 &b) {
    Mat4 r{};
    for (int c = 0; c < 4; c++)
        for (int rr = 0; rr < 4; rr++) {
            double s = 0;
            for (int k = 0; k < 4; k++) s += a.m[k * 4 + rr] * b.m[c * 4 + k];
            r.m[c * 4 + rr] = s;
        }
    return r;
}

Mat4 node_local(const tinygltf::Node &n) {
    if (n.matrix.size() == 16) {
        Mat4 r;
        for (int i = 0; i < 16; i++) r.m[i] = n.matrix[i];
        return r;
    }
    Mat4 t = identity(), r = identity(), s = identity();
    if (n.translation.size() == 3)
        for (int i = 0; i < 3; i++) t.m[12 + i] = n.translation[i];
    if (n.rotation.size() == 4) {
        double x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
        double len = std::sqrt(x * x + y * y + z * z + w * w);
        if (len > 0) { x /= len; y /= len; z /= len; w /= len; }
        r.m[0] = 1 - 2 * (y * y + z * z); r.m[4] = 2 * (x * y - z * w);     r.m[8] = 2 * (x * z + y * w);
        r.m[1] = 2 * (x * y + z * w);     r.m[5] = 1 - 2 * (x * x + z * z); r.m[9] = 2 * (y * z - x * w);
        r.m[2] = 2 * (x * z - y * w);     r.m[6] = 2 * (y * z + x * w);     r.m[10] = 1 - 2 * (x * x + y * y);
    }
    if (n.scale.size() == 3)
        for (int i = 0; i < 3; i++) s.m[i * 5] = n.scale[i];
    return mul(t, mul(r, s));
}

// The node hierarchy must be a forest: every child index valid, no node
// with two parents (shared children make the walk exponential), no cycle,
// and a scene's roots are nodes without a parent.
void check_forest(const tinygltf::Model &m) {
    const int n = (int)m.nodes.size();
    std::vector<int> parent(n, -1);
    for (int p = 0; p < n; p++)
        for (size_t k = 0; k < m.nodes[p].children.size(); k++) {
            int c = m.nodes[p].children[k];
            if (c < 0 || c >= n) fail(FG_EINVAL, "nodes[%d].children[%zu]: node %d does not exist", p, k, c);
            if (parent[c] >= 0)
                fail(FG_EINVAL, "nodes[%d] is a child of both nodes[%d] and nodes[%d] (the node hierarchy must be a tree)",
                     c, parent[c], p);
            parent[c] = p;
        }
    // With one parent at most, a node is in a cycle exactly when no
    // parentless node reaches it.
    std::vector<char> reached(n, 0);
    std::vector<int> stack;
    for (int r = 0; r < n; r++) {
        if (parent[r] >= 0) continue;
        stack.push_back(r);
        while (!stack.empty()) {
            int v = stack.back();
            stack.pop_back();
            reached[v] = 1;
            for (int c : m.nodes[v].children) stack.push_back(c);
        }
    }
    for (int v = 0; v < n; v++)
        if (!reached[v]) fail(FG_EINVAL, "nodes[%d]: the node hierarchy has a cycle (through nodes[%d])", v, parent[v]);
    std::vector<size_t> listed_in(n, SIZE_MAX);  // the scene that lists a root
    for (size_t s = 0; s < m.scenes.size(); s++)
        for (size_t k = 0; k < m.scenes[s].nodes.size(); k++) {
            int r = m.scenes[s].nodes[k];
            if (r < 0 || r >= n) fail(FG_EINVAL, "scenes[%zu].nodes[%zu]: node %d does not exist", s, k, r);
            if (parent[r] >= 0)
                fail(FG_EINVAL, "scenes[%zu].nodes[%zu]: nodes[%d] is a root of the scene but a child of nodes[%d]", s,
                     k, r, parent[r]);
            if (listed_in[r] == s) fail(FG_EINVAL, "scenes[%zu].nodes[%zu]: nodes[%d] is listed twice", s, k, r);
            listed_in[r] = s;
        }
}

// Depth-first (children in order) from `root`, for the first node with a
// mesh; fills its world matrix.  Iterative, each node once: the hierarchy
// is a forest (check_forest).
bool find_mesh_node(const tinygltf::Model &m, int root, const char *name, int *mesh, Mat4 *world, int *node_out) {
    std::vector<std::pair<int, Mat4>> stack;
    stack.push_back({root, identity()});
    while (!stack.empty()) {
        int node = stack.back().first;
        const tinygltf::Node &n = m.nodes[node];
        Mat4 w = mul(stack.back().second, node_local(n));
        stack.pop_back();
        if (n.mesh >= 0 && n.mesh < (int)m.meshes.size() &&
            (!name || !*name || n.name == name || m.meshes[n.mesh].name == name)) {
            *mesh = n.mesh;
            *world = w;
            *node_out = node;
            return true;
        }
        for (size_t k = n.children.size(); k-- > 0;) stack.push_back({n.children[k], w});
    }
    return false;
}

int num_components(int type) {
    switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return -1;
    }
}

int component_size(int ct) {
    switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return -1;
    }
}

// A bounds-checked view of one accessor's bytes.
struct View {
    const unsigned char *base;
    size_t stride, count;
    int comps, ctype;
    bool normalized;
};

// `sparse_ok`: the caller applies the accessor's sparse substitution itself.
View accessor_view(const tinygltf::Model &m, int index, const char *what, bool sparse_ok = false) {
    if (index < 0 || index >= (int)m.accessors.size())
        fail(FG_EINVAL, "%s: accessor %d does not exist", what, index);
    const tinygltf::Accessor &a = m.accessors[index];
    if (a.sparse.isSparse && !sparse_ok) fail(FG_EINVAL, "%s: accessors[%d] is sparse (not supported)", what, index);
    if (a.bufferView < 0 || a.bufferView >= (int)m.bufferViews.size())
        fail(FG_EINVAL, "%s: accessors[%d] has no buffer view", what, index);
    const tinygltf::BufferView &bv = m.bufferViews[a.bufferView];
    if (bv.buffer < 0 || bv.buffer >= (int)m.buffers.size())
        fail(FG_EINVAL, "%s: bufferViews[%d] names a missing buffer", what, a.bufferView);
    const tinygltf::Buffer &buf = m.buffers[bv.buffer];
    int comps = num_components(a.type), csize = component_size(a.componentType);
    if (comps < 0 || csize < 0) fail(FG_EINVAL, "%s: accessors[%d] has an unsupported type", what, index);
    size_t elem = (size_t)comps * (size_t)csize;
    size_t stride = bv.byteStride ? bv.byteStride : elem;
    if (stride < elem) fail(FG_EINVAL, "%s: bufferViews[%d] stride is smaller than an element", what, a.bufferView);
    if (bv.byteOffset > buf.data.size() || bv.byteLength > buf.data.size() - bv.byteOffset)
        fail(FG_EINVAL, "%s: bufferViews[%d] lies outside buffers[%d]", what, a.bufferView, bv.buffer);
    if (a.count > 0) {
        size_t need = a.byteOffset + stride * (a.count - 1) + elem;
        if (a.byteOffset > bv.byteLength || need > bv.byteLength || (a.count - 1) > SIZE_MAX / stride)
            fail(FG_EINVAL, "%s: accessors[%d] reads past the end of bufferViews[%d]", what, index, a.bufferView);
    }
    return View{buf.data.data() + bv.byteOffset + a.byteOffset, stride, a.count, comps, a.componentType,
                a.normalized};
}

double read_component(const View &v, size_t i, int c) {
    const unsigned char *p = v.base + i * v.stride + (size_t)c * component_size(v.ctype);
    switch (v.ctype) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; memcpy(&f, p, 4); return f; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return v.normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
        double x = (signed char)p[0];
        return v.normalized ? std::fmax(x / 127.0, -1.0) : x;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t u; memcpy(&u, p, 2);
        return v.normalized ? u / 65535.0 : u;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t s; memcpy(&s, p, 2);
        return v.normalized ? std::fmax(s / 32767.0, -1.0) : s;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t u; memcpy(&u, p, 4); return u; }
    default: return NAN;
    }
}

uint32_t read_index(const View &v, size_t i) {
    const unsigned char *p = v.base + i * v.stride;
    switch (v.ctype) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return p[0];
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t u; memcpy(&u, p, 2); return u; }
    default: { uint32_t u; memcpy(&u, p, 4); return u; }
    }
}

// Bounds-checked bytes of `count` elements of `elem` bytes packed at
// `offset` in bufferViews[bvi] (a sparse accessor's index or value list).
const unsigned char *packed_range(const tinygltf::Model &m, int bvi, size_t offset, size_t elem, size_t count,
                                  const char *what) {
    if (bvi < 0 || bvi >= (int)m.bufferViews.size()) fail(FG_EINVAL, "%s: bufferView %d does not exist", what, bvi);
    const tinygltf::BufferView &bv = m.bufferViews[bvi];
    if (bv.buffer < 0 || bv.buffer >= (int)m.buffers.size())
        fail(FG_EINVAL, "%s: bufferViews[%d] names a missing buffer", what, bvi);
    const tinygltf::Buffer &buf = m.buffers[bv.buffer];
    if (bv.byteOffset > buf.data.size() || bv.byteLength > buf.data.size() - bv.byteOffset)
        fail(FG_EINVAL, "%s: bufferViews[%d] lies outside buffers[%d]", what, bvi, bv.buffer);
    if (count > 0 && (count > SIZE_MAX / elem || offset > bv.byteLength || count * elem > bv.byteLength - offset))
        fail(FG_EINVAL, "%s: sparse data reads past the end of bufferViews[%d]", what, bvi);
    return buf.data.data() + bv.byteOffset + offset;
}

// A morph target's POSITION displacements (dense or sparse, float VEC3),
// `nv` vertices, mapped by the 3×3 part of the world matrix `w` (a
// displacement does not translate) into out[3·nv].
void read_target_positions(const tinygltf::Model &m, int index, size_t nv, const double *w, float *out,
                           const char *what) {
    if (index < 0 || index >= (int)m.accessors.size())
        fail(FG_EINVAL, "%s: accessor %d does not exist", what, index);
    const tinygltf::Accessor &a = m.accessors[index];
    if (num_components(a.type) != 3 || a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || a.count != nv)
        fail(FG_EINVAL, "%s: POSITION must be float VEC3 with one entry per vertex (%zu)", what, nv);
    std::vector<double> d(3 * nv, 0.0);
    if (a.bufferView >= 0) {  // the base values (zeros without a buffer view)
        View v = accessor_view(m, index, what, true);
        for (size_t i = 0; i < nv; i++)
            for (int c = 0; c < 3; c++) d[3 * i + c] = read_component(v, i, c);
    }
    if (a.sparse.isSparse) {
        if (a.sparse.count < 0 || (size_t)a.sparse.count > nv)
            fail(FG_EINVAL, "%s: sparse count %d is not in [0, %zu]", what, a.sparse.count, nv);
        size_t n = (size_t)a.sparse.count;
        int ict = a.sparse.indices.componentType;
        if (ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            fail(FG_EINVAL, "%s: sparse indices must be unsigned byte, short or int", what);
        size_t isz = (size_t)component_size(ict);
        if (a.sparse.indices.byteOffset < 0 || a.sparse.values.byteOffset < 0)
            fail(FG_EINVAL, "%s: negative sparse byteOffset", what);
        View vi{packed_range(m, a.sparse.indices.bufferView, (size_t)a.sparse.indices.byteOffset, isz, n, what), isz, n,
                1, ict, false};
        View vv{packed_range(m, a.sparse.values.bufferView, (size_t)a.sparse.values.byteOffset, 12, n, what), 12, n, 3,
                TINYGLTF_COMPONENT_TYPE_FLOAT, false};
        for (size_t k = 0; k < n; k++) {
            uint32_t i = read_index(vi, k);
            if (i >= nv) fail(FG_EINVAL, "%s: sparse index %zu is %u, out of range (%zu vertices)", what, k, i, nv);
            for (int c = 0; c < 3; c++) d[3 * i + c] = read_component(vv, k, c);
        }
    }
    for (size_t i = 0; i < nv; i++) {
        double x = d[3 * i], y = d[3 * i + 1], z = d[3 * i + 2];
        if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
            fail(FG_EINVAL, "%s: POSITION of vertex %zu is not finite", what, i);
        for (int r = 0; r < 3; r++) {
            double t = w[r] * x + w[4 + r] * y + w[8 + r] * z;
            if (!std::isfinite(t) || std::fabs(t) > 3.0e38)
                fail(FG_EINVAL, "%s: transformed POSITION of vertex %zu is not finite", what, i);
            out[3 * i + r] = (float)t;
        }
    }
}

// The mesh's target names from mesh.extras.targetNames ("" where absent).
std::vector<std::string> target_names(const tinygltf::Mesh &me, size_t count) {
    std::vector<std::string> names(count);
    if (me.extras.IsObject() && me.extras.Has("targetNames")) {
        const tinygltf::Value &tn = me.extras.Get("targetNames");
        if (tn.IsArray())
            for (size_t j = 0; j < count && j < tn.ArrayLen(); j++)
                if (tn.Get((int)j).IsString()) names[j] = tn.Get((int)j).Get<std::string>();
    }
    return names;
}

// Bounds on what a head file may make us read: the .gltf/.glb itself, and
// all its buffers together.
const size_t kMaxFileBytes = (size_t)256 << 20;
const size_t kMaxBufferBytes = (size_t)512 << 20;

struct FileId {
    dev_t dev;
    ino_t ino;
    bool operator<(const FileId &o) const { return dev != o.dev ? dev < o.dev : ino < o.ino; }
};

// What the JSON declares, read before tinygltf loads anything: the files
// its buffers name (by identity, with their byteLength).  Only those are
// ever read; an image file is not (images are not used for geometry).
struct Declared {
    std::map<FileId, size_t> buffer_files;
};

// The whole file, a regular one only (a FIFO would block), bounded.
std::vector<unsigned char> read_whole(const char *path, size_t max_bytes) {
    const char *why = nullptr;
    off_t size = 0;
    int fd = fg_file_open_read(path, &why, &size);
    if (fd < 0) fail(FG_EIO, "cannot open: %s", why);
    if ((uint64_t)size > max_bytes) {
        close(fd);
        fail(FG_EINVAL, "%lld bytes: larger than the %zu MB a head file may be", (long long)size, max_bytes >> 20);
    }
    std::vector<unsigned char> data((size_t)size);
    size_t got = 0;
    while (got < data.size()) {
        ssize_t k = read(fd, data.data() + got, data.size() - got);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) break;
        got += (size_t)k;
    }
    close(fd);
    if (got != data.size()) fail(FG_EIO, "read error (the file changed while read?)");
    return data;
}

std::string base_dir(const char *path) {
    const char *slash = strrchr(path, '/');
    return slash ? std::string(path, (size_t)(slash - path)) : std::string();
}

// The JSON of a .gltf, or the JSON chunk of a .glb.
std::string json_text(const std::vector<unsigned char> &data, bool glb) {
    if (!glb) return std::string(data.begin(), data.end());
    if (data.size() < 20 || memcmp(data.data() + 16, "JSON", 4) != 0)
        fail(FG_EINVAL, "not a readable glTF 2.0 file: no JSON chunk after the GLB header");
    uint32_t len = (uint32_t)data[12] | (uint32_t)data[13] << 8 | (uint32_t)data[14] << 16 | (uint32_t)data[15] << 24;
    if (len > data.size() - 20) fail(FG_EINVAL, "not a readable glTF 2.0 file: the JSON chunk runs past the end");
    return std::string(data.begin() + 20, data.begin() + 20 + len);
}

// Line and column of byte `at` of `text`.
void line_col(const std::string &text, size_t at, int *line, int *col) {
    *line = 1;
    *col = 1;
    for (size_t i = 0; i < at && i < text.size(); i++) {
        if (text[i] == '\n') { ++*line; *col = 1; }
        else ++*col;
    }
}

std::string uri_file(const char *gltf_path, const std::string &uri);

// 1 if `file` (an existing file) lies, links resolved, in the folder of
// the glTF file or below it.  A head file is untrusted input: a buffer uri
// of "../../.." must not read another file into the mesh data.
bool beside_gltf(const char *gltf_path, const std::string &file) {
    const char *slash = strrchr(gltf_path, '/');
    std::string dir = slash ? std::string(gltf_path, (size_t)(slash - gltf_path)) : std::string(".");
    char *rdir = realpath(dir.empty() ? "/" : dir.c_str(), nullptr);
    char *rfile = realpath(file.c_str(), nullptr);
    bool inside = false;
    if (rdir && rfile) {
        size_t n = strlen(rdir);
        if (n == 1) n = 0;  // the root folder: every file is below it
        inside = strncmp(rfile, rdir, n) == 0 && rfile[n] == '/';
    }
    free(rdir);
    free(rfile);
    return inside;
}

// The buffers' declared sizes, checked against what exists before any of
// them is read: at most one buffer in the .glb's BIN chunk and no larger
// than the file, no more than kMaxBufferBytes in all.
// A key given twice: cJSON keeps the first, tinygltf's parser the last,
// so the checks below would not see what tinygltf loads.
void refuse_duplicate_keys(const cJSON *obj, const char *where) {
    std::vector<const char *> keys;
    for (const cJSON *k = obj ? obj->child : nullptr; k; k = k->next)
        if (k->string) keys.push_back(k->string);
    std::sort(keys.begin(), keys.end(), [](const char *a, const char *b) { return strcmp(a, b) < 0; });
    for (size_t i = 1; i < keys.size(); i++)
        if (strcmp(keys[i - 1], keys[i]) == 0) fail(FG_EINVAL, "%s: the key \"%s\" appears twice", where, keys[i]);
}

Declared declared_buffers(const char *path, const std::string &json, size_t file_size) {
    Declared d;
    // Malformed or deeply nested JSON is refused here: tinygltf's parser
    // recurses without a limit (200k nested arrays overflow the stack).
    cJSON *j = cJSON_ParseWithLength(json.data(), json.size());
    if (!j) {
        const char *at = cJSON_GetErrorPtr();
        int line = 0, col = 0;
        line_col(json, at && at >= json.data() ? (size_t)(at - json.data()) : 0, &line, &col);
        fail(FG_EINVAL, "not a readable glTF 2.0 file: malformed JSON, or nested deeper than %d levels, at %d:%d",
             CJSON_NESTING_LIMIT, line, col);
    }
    struct Free {
        cJSON *j;
        ~Free() { cJSON_Delete(j); }
    } free_j{j};
    if (cJSON_IsObject(j)) refuse_duplicate_keys(j, "the top-level object");
    const cJSON *bufs = cJSON_GetObjectItemCaseSensitive(j, "buffers");
    if (!cJSON_IsArray(bufs)) return d;
    double total = 0;
    int in_bin = -1, i = -1;
    const cJSON *b;
    cJSON_ArrayForEach(b, bufs) {
        i++;
        char where[32];
        snprintf(where, sizeof where, "buffers[%d]", i);
        if (cJSON_IsObject(b)) refuse_duplicate_keys(b, where);
        const cJSON *bl = cJSON_GetObjectItemCaseSensitive(b, "byteLength");
        if (!cJSON_IsNumber(bl) || !(bl->valuedouble >= 0)) continue;  // tinygltf says what is wrong
        double len = bl->valuedouble;
        if ((total += len) > (double)kMaxBufferBytes)
            fail(FG_EINVAL, "buffers: %.0f bytes or more in all: larger than the %zu MB a head may have", total,
                 kMaxBufferBytes >> 20);
        const cJSON *u = cJSON_GetObjectItemCaseSensitive(b, "uri");
        std::string uri = cJSON_IsString(u) ? u->valuestring : "";
        if (uri.empty()) {
            if (in_bin >= 0) fail(FG_EINVAL, "buffers[%d]: only one buffer can be the BIN chunk (buffers[%d] is)", i, in_bin);
            if (len > (double)file_size) fail(FG_EINVAL, "buffers[%d]: byteLength %.0f is larger than the file", i, len);
            in_bin = i;
            continue;
        }
        if (uri.compare(0, 5, "data:") == 0) {
            if (len > (double)uri.size()) fail(FG_EINVAL, "buffers[%d]: byteLength %.0f is larger than its data URI", i, len);
            continue;
        }
        struct stat st;
        std::string f = uri_file(path, uri);
        if (stat(f.c_str(), &st) != 0) fail(FG_EIO, "buffers[%d]: cannot open %s: %s", i, f.c_str(), strerror(errno));
        if (!S_ISREG(st.st_mode)) fail(FG_EIO, "buffers[%d]: %s: not a regular file", i, f.c_str());
        if (!beside_gltf(path, f))
            fail(FG_EINVAL, "buffers[%d]: uri \"%s\" reaches %s, outside the glTF file's folder: a buffer must lie in "
                 "that folder or below it", i, uri.c_str(), f.c_str());
        if ((double)st.st_size != len)
            fail(FG_EINVAL, "buffers[%d]: %s has %lld bytes, byteLength says %.0f", i, f.c_str(), (long long)st.st_size, len);
        d.buffer_files[FileId{st.st_dev, st.st_ino}] = (size_t)len;
    }
    return d;
}

// tinygltf's file access, narrowed: no path expansion, existence by
// stat() (its own test opens the file, and a FIFO blocks), and only the
// declared buffer files are read, each whole, regular files only.
bool fs_exists(const std::string &path, void *) {
    struct stat st;
    return stat(path.c_str(), &st) == 0;
}

std::string fs_expand(const std::string &path, void *) { return path; }

bool fs_read(std::vector<unsigned char> *out, std::string *err, const std::string &path, void *user) {
    const Declared *d = static_cast<const Declared *>(user);
    const char *why = nullptr;
    off_t size = 0;
    int fd = fg_file_open_read(path.c_str(), &why, &size);
    if (fd < 0) {
        if (err) *err = why;
        return false;
    }
    struct stat st;
    auto it = fstat(fd, &st) == 0 ? d->buffer_files.find(FileId{st.st_dev, st.st_ino}) : d->buffer_files.end();
    if (it == d->buffer_files.end() || it->second != (size_t)size) {
        close(fd);
        if (err) *err = "not read (only the buffers are, and images are not used)";
        return false;
    }
    out->resize((size_t)size);
    size_t got = 0;
    while (got < out->size()) {
        ssize_t k = read(fd, out->data() + got, out->size() - got);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) break;
        got += (size_t)k;
    }
    close(fd);
    if (got != out->size()) {
        if (err) *err = "read error";
        return false;
    }
    return true;
}

void read_file(const char *path, tinygltf::Model *model) {
    std::vector<unsigned char> data = read_whole(path, kMaxFileBytes);
    size_t n = strlen(path);
    bool glb = n >= 4 && (strcmp(path + n - 4, ".glb") == 0 || strcmp(path + n - 4, ".GLB") == 0);
    if (data.size() >= 4 && memcmp(data.data(), "glTF", 4) == 0) glb = true;
    if (data.empty()) fail(FG_EINVAL, "not a readable glTF 2.0 file: the file is empty");
    Declared declared = declared_buffers(path, json_text(data, glb), data.size());
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(skip_image, nullptr);
    loader.SetFsCallbacks(tinygltf::FsCallbacks{fs_exists, fs_expand, fs_read, nullptr, &declared});
    std::string err, warn, dir = base_dir(path);
    bool ok = glb ? loader.LoadBinaryFromMemory(model, &err, &warn, data.data(), (unsigned)data.size(), dir)
                  : loader.LoadASCIIFromString(model, &err, &warn, (const char *)data.data(), (unsigned)data.size(), dir);
    if (!ok) {
        while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
        for (char &c : err)
            if (c == '\n') c = ' ';
        fail(FG_EINVAL, "not a readable glTF 2.0 file: %s", err.empty() ? "unknown error" : err.c_str());
    }
}

int hex_digit(int c) {
    return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
}

// A URI's file name as tinygltf opens it: %XX decoded, joined to the
// glTF's directory.
std::string uri_file(const char *gltf_path, const std::string &uri) {
    std::string name;
    for (size_t i = 0; i < uri.size(); i++) {
        int hi, lo;
        if (uri[i] == '%' && i + 2 < uri.size() && (hi = hex_digit(uri[i + 1])) >= 0 && (lo = hex_digit(uri[i + 2])) >= 0) {
            name += (char)(hi * 16 + lo);
            i += 2;
        } else {
            name += uri[i];
        }
    }
    const char *slash = strrchr(gltf_path, '/');
    if (!slash) return name;
    return std::string(gltf_path, (size_t)(slash - gltf_path)) + "/" + name;
}

// Every external buffer and image of the model, once each.
void list_files(const char *path, const tinygltf::Model &m, fg_gltf_mesh *out) {
    std::vector<std::string> files;
    std::set<std::string> seen;  // a search of `files` per URI was quadratic
    auto add = [&](const std::string &uri) {
        if (uri.empty() || uri.compare(0, 5, "data:") == 0) return;
        std::string f = uri_file(path, uri);
        if (seen.insert(f).second) files.push_back(f);
    };
    for (const tinygltf::Buffer &b : m.buffers) add(b.uri);
    for (const tinygltf::Image &im : m.images) add(im.uri);
    if (files.empty()) return;
    out->files = (char **)calloc(files.size(), sizeof *out->files);
    if (!out->files) fail(FG_ENOMEM, "out of memory");
    for (const std::string &f : files) {
        char *c = strdup(f.c_str());
        if (!c) fail(FG_ENOMEM, "out of memory");
        out->files[out->file_count++] = c;
    }
}

void load(const char *path, const char *mesh_name, fg_gltf_mesh *out) {
    tinygltf::Model m;
    read_file(path, &m);
    check_forest(m);
    list_files(path, m, out);
    if (m.meshes.empty()) fail(FG_EINVAL, "the file has no mesh");

    int mesh = -1, node = -1;
    Mat4 world = identity();
    int scene = m.defaultScene >= 0 && m.defaultScene < (int)m.scenes.size() ? m.defaultScene : 0;
    if (!m.scenes.empty()) {
        for (int root : m.scenes[scene].nodes)
            if (find_mesh_node(m, root, mesh_name, &mesh, &world, &node)) break;
    }
    if (mesh < 0 && mesh_name && *mesh_name) {
        for (size_t k = 0; k < m.meshes.size() && mesh < 0; k++)
            if (m.meshes[k].name == mesh_name) mesh = (int)k;
        if (mesh < 0) fail(FG_EINVAL, "no node or mesh is named \"%s\"", mesh_name);
    }
    if (mesh < 0) { mesh = 0; world = identity(); }
    out->mesh_index = mesh;
    out->node_index = node;

    // Normal matrix = inverse transpose of the upper 3×3.
    const double *w = world.m;
    double a[9] = {w[0], w[4], w[8], w[1], w[5], w[9], w[2], w[6], w[10]};  // row-major 3×3
    double det = a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) +
                 a[2] * (a[3] * a[7] - a[4] * a[6]);
    if (!(std::fabs(det) > 1e-30) || !std::isfinite(det))
        fail(FG_EINVAL, "nodes[%d]: the transform is singular or not finite", node);
    double nm[9];  // inverse transpose (cofactors / det)
    nm[0] = (a[4] * a[8] - a[5] * a[7]) / det; nm[1] = -(a[3] * a[8] - a[5] * a[6]) / det;
    nm[2] = (a[3] * a[7] - a[4] * a[6]) / det; nm[3] = -(a[1] * a[8] - a[2] * a[7]) / det;
    nm[4] = (a[0] * a[8] - a[2] * a[6]) / det; nm[5] = -(a[0] * a[7] - a[1] * a[6]) / det;
    nm[6] = (a[1] * a[5] - a[2] * a[4]) / det; nm[7] = -(a[0] * a[5] - a[2] * a[3]) / det;
    nm[8] = (a[0] * a[4] - a[1] * a[3]) / det;
    bool flip = det < 0;

    const tinygltf::Mesh &me = m.meshes[mesh];
    std::vector<float> pos, nrm, uv, col;
    std::vector<uint32_t> idx;
    std::vector<std::vector<float>> targets;  // per target, V × 3
    size_t ntargets = 0;
    bool have_n = true, have_uv = true, have_col = true;
    char what[96];
    for (size_t pi = 0; pi < me.primitives.size(); pi++) {
        const tinygltf::Primitive &p = me.primitives[pi];
        snprintf(what, sizeof what, "meshes[%d].primitives[%zu]", mesh, pi);
        if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
            p.mode != TINYGLTF_MODE_TRIANGLE_FAN)
            fail(FG_EINVAL, "%s: mode %d is not triangles (points and lines cannot be a face)", what, p.mode);
        auto ip = p.attributes.find("POSITION");
        if (ip == p.attributes.end()) fail(FG_EINVAL, "%s: no POSITION attribute", what);
        View vp = accessor_view(m, ip->second, what);
        if (vp.comps != 3) fail(FG_EINVAL, "%s: POSITION is not VEC3", what);
        size_t base = pos.size() / 3, nv = vp.count;
        if (base + nv > UINT32_MAX) fail(FG_EINVAL, "%s: too many vertices", what);
        for (size_t i = 0; i < nv; i++) {
            double x = read_component(vp, i, 0), y = read_component(vp, i, 1), z = read_component(vp, i, 2);
            if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
                fail(FG_EINVAL, "%s: POSITION of vertex %zu is not finite", what, i);
            for (int r = 0; r < 3; r++) {
                double v = w[r] * x + w[4 + r] * y + w[8 + r] * z + w[12 + r];
                if (!std::isfinite(v) || std::fabs(v) > 3.0e38)
                    fail(FG_EINVAL, "%s: transformed POSITION of vertex %zu is not finite", what, i);
                pos.push_back((float)v);
            }
        }
        if (pi == 0) ntargets = p.targets.size();
        if (p.targets.size() != ntargets)
            fail(FG_EINVAL, "%s: %zu morph targets, primitives[0] has %zu (every primitive must have as many)", what,
                 p.targets.size(), ntargets);
        for (size_t j = 0; j < ntargets; j++) {
            char twhat[128];
            snprintf(twhat, sizeof twhat, "%s.targets[%zu]", what, j);
            std::vector<float> d(3 * nv, 0.0f);
            auto tp = p.targets[j].find("POSITION");
            if (tp != p.targets[j].end()) read_target_positions(m, tp->second, nv, w, d.data(), twhat);
            if (targets.size() < ntargets) targets.resize(ntargets);
            targets[j].insert(targets[j].end(), d.begin(), d.end());
        }
        auto in = p.attributes.find("NORMAL");
        if (in != p.attributes.end() && have_n) {
            View vn = accessor_view(m, in->second, what);
            if (vn.comps != 3 || vn.count != nv) fail(FG_EINVAL, "%s: NORMAL does not match POSITION", what);
            for (size_t i = 0; i < nv; i++) {
                double x = read_component(vn, i, 0), y = read_component(vn, i, 1), z = read_component(vn, i, 2);
                if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
                    fail(FG_EINVAL, "%s: NORMAL of vertex %zu is not finite", what, i);
                double t[3];
                for (int r = 0; r < 3; r++) t[r] = nm[3 * r] * x + nm[3 * r + 1] * y + nm[3 * r + 2] * z;
                double len = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
                if (!(len > 0)) { t[0] = 0; t[1] = 0; t[2] = 1; len = 1; }  // degenerate: any unit
                for (int r = 0; r < 3; r++) nrm.push_back((float)(t[r] / len));
            }
        } else {
            have_n = false;
        }
        auto it = p.attributes.find("TEXCOORD_0");
        if (it != p.attributes.end() && have_uv) {
            View vt = accessor_view(m, it->second, what);
            if (vt.comps != 2 || vt.count != nv) fail(FG_EINVAL, "%s: TEXCOORD_0 does not match POSITION", what);
            for (size_t i = 0; i < nv; i++)
                for (int c = 0; c < 2; c++) {
                    double v = read_component(vt, i, c);
                    if (!std::isfinite(v)) fail(FG_EINVAL, "%s: TEXCOORD_0 of vertex %zu is not finite", what, i);
                    uv.push_back((float)v);
                }
        } else {
            have_uv = false;
        }
        auto ic = p.attributes.find("COLOR_0");
        if (ic != p.attributes.end() && have_col) {
            // RGB of VEC3 or VEC4 (the alpha is not part of a face's colour).
            View vc = accessor_view(m, ic->second, what);
            if ((vc.comps != 3 && vc.comps != 4) || vc.count != nv)
                fail(FG_EINVAL, "%s: COLOR_0 does not match POSITION (VEC3 or VEC4, one per vertex)", what);
            for (size_t i = 0; i < nv; i++)
                for (int c = 0; c < 3; c++) {
                    double v = read_component(vc, i, c);
                    if (!(v >= 0 && v <= 1)) fail(FG_EINVAL, "%s: COLOR_0 of vertex %zu is not in [0, 1]", what, i);
                    col.push_back((float)v);
                }
        } else {
            have_col = false;
        }

        std::vector<uint32_t> prim;
        if (p.indices >= 0) {
            View vi = accessor_view(m, p.indices, what);
            if (vi.comps != 1 || (vi.ctype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                                  vi.ctype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                                  vi.ctype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
                fail(FG_EINVAL, "%s: indices must be unsigned byte, short or int scalars", what);
            prim.resize(vi.count);
            for (size_t i = 0; i < vi.count; i++) {
                uint32_t k = read_index(vi, i);
                if (k >= nv) fail(FG_EINVAL, "%s: index %zu is %u, out of range (%zu vertices)", what, i, k, nv);
                prim[i] = k;
            }
        } else {
            prim.resize(nv);
            for (size_t i = 0; i < nv; i++) prim[i] = (uint32_t)i;
        }
        // Expand to a triangle list; degenerate triangles (restart-like
        // repeats) are dropped because they carry no surface.
        auto emit = [&](uint32_t i0, uint32_t i1, uint32_t i2) {
            if (i0 == i1 || i1 == i2 || i0 == i2) return;
            if (flip) std::swap(i1, i2);
            idx.push_back((uint32_t)base + i0);
            idx.push_back((uint32_t)base + i1);
            idx.push_back((uint32_t)base + i2);
        };
        if (p.mode == TINYGLTF_MODE_TRIANGLES) {
            if (prim.size() % 3) fail(FG_EINVAL, "%s: %zu indices is not a multiple of 3", what, prim.size());
            for (size_t i = 0; i + 2 < prim.size(); i += 3) emit(prim[i], prim[i + 1], prim[i + 2]);
        } else if (p.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
            for (size_t i = 0; i + 2 < prim.size(); i++)
                if (i % 2 == 0) emit(prim[i], prim[i + 1], prim[i + 2]);
                else emit(prim[i + 1], prim[i], prim[i + 2]);
        } else {
            for (size_t i = 1; i + 1 < prim.size(); i++) emit(prim[0], prim[i], prim[i + 1]);
        }
    }
    if (pos.empty()) fail(FG_EINVAL, "meshes[%d]: no vertices", mesh);
    if (idx.empty()) fail(FG_EINVAL, "meshes[%d]: no triangles", mesh);

    size_t V = pos.size() / 3, T = idx.size() / 3;
    out->positions = (float *)malloc(pos.size() * sizeof(float));
    out->indices = (uint32_t *)malloc(idx.size() * sizeof(uint32_t));
    if (have_n) out->normals = (float *)malloc(nrm.size() * sizeof(float));
    if (have_uv) out->uvs = (float *)malloc(uv.size() * sizeof(float));
    if (have_col) out->colors = (float *)malloc(col.size() * sizeof(float));
    if (!out->positions || !out->indices || (have_n && !out->normals) || (have_uv && !out->uvs) ||
        (have_col && !out->colors)) {
        fg_gltf_mesh_free(out);
        fail(FG_ENOMEM, "out of memory");
    }
    memcpy(out->positions, pos.data(), pos.size() * sizeof(float));
    memcpy(out->indices, idx.data(), idx.size() * sizeof(uint32_t));
    if (have_n) memcpy(out->normals, nrm.data(), nrm.size() * sizeof(float));
    if (have_uv) memcpy(out->uvs, uv.data(), uv.size() * sizeof(float));
    if (have_col) memcpy(out->colors, col.data(), col.size() * sizeof(float));
    out->vertex_count = V;
    out->triangle_count = T;
    if (ntargets) {
        if (ntargets > SIZE_MAX / (3 * V * sizeof(float))) fail(FG_ENOMEM, "out of memory");
        out->targets = (float *)malloc(ntargets * 3 * V * sizeof(float));
        out->target_names = (char **)calloc(ntargets, sizeof *out->target_names);
        if (!out->targets || !out->target_names) fail(FG_ENOMEM, "out of memory");
        out->target_count = ntargets;
        std::vector<std::string> names = target_names(me, ntargets);
        for (size_t j = 0; j < ntargets; j++) {
            memcpy(out->targets + j * 3 * V, targets[j].data(), 3 * V * sizeof(float));
            if (!(out->target_names[j] = strdup(names[j].c_str()))) fail(FG_ENOMEM, "out of memory");
        }
    }
    const char *nm_src = me.name.c_str();
    if (!*nm_src) {
        nm_src = strrchr(path, '/');
        nm_src = nm_src ? nm_src + 1 : path;
    }
    snprintf(out->name, sizeof out->name, "%s", nm_src);
}

}  // namespace

extern "C" int fg_gltf_read(const char *path, fg_gltf_mesh *out, char *err, size_t err_size) {
    return fg_gltf_read_named(path, nullptr, out, err, err_size);
}

extern "C" int fg_gltf_read_named(const char *path, const char *mesh_name, fg_gltf_mesh *out, char *err,
                                  size_t err_size) {
    memset(out, 0, sizeof *out);
    out->mesh_index = out->node_index = -1;
    try {
        load(path, mesh_name, out);
        return 0;
    } catch (const Fail &f) {
        fg_gltf_mesh_free(out);
        if (err && err_size) snprintf(err, err_size, "%s: %s", path, f.msg.c_str());
        return f.code;
    } catch (const std::bad_alloc &) {
        fg_gltf_mesh_free(out);
        if (err && err_size) snprintf(err, err_size, "%s: out of memory", path);
        return FG_ENOMEM;
    } catch (...) {
        fg_gltf_mesh_free(out);
        if (err && err_size) snprintf(err, err_size, "%s: not a readable glTF 2.0 file", path);
        return FG_EINVAL;
    }
}

extern "C" void fg_gltf_mesh_free(fg_gltf_mesh *m) {
    if (!m) return;
    free(m->positions);
    free(m->normals);
    free(m->uvs);
    free(m->colors);
    free(m->indices);
    for (size_t i = 0; i < m->file_count; i++) free(m->files[i]);
    free(m->files);
    for (size_t j = 0; j < m->target_count && m->target_names; j++) free(m->target_names[j]);
    free(m->target_names);
    free(m->targets);
    memset(m, 0, sizeof *m);
}

// ======================================================================
// WRITER: mesh + morph targets + animation.
// ======================================================================

namespace {

// The JSON is written directly: the document is small and fixed in shape,
// and a tinygltf model serialised through nlohmann::json costs more and
// cannot write its binary chunk in place.  Numbers are printed so that they
// read back exactly.
std::string num(double x) {
    char b[32];
    for (int digits = 15; digits <= 17; digits++) {
        snprintf(b, sizeof b, "%.*g", digits, x);
        if (strtod(b, nullptr) == x) break;
    }
    return b;
}

std::string num(size_t x) { return std::to_string(x); }

// Names are JSON strings: valid UTF-8, with quotes, backslashes and control
// characters escaped.
bool valid_utf8(const std::string &s) {
    for (size_t i = 0; i < s.size();) {
        const unsigned char c = (unsigned char)s[i];
        const size_t tail = c < 0x80 ? 0 : (c & 0xe0) == 0xc0 ? 1 : (c & 0xf0) == 0xe0 ? 2 : (c & 0xf8) == 0xf0 ? 3 : 4;
        if (tail == 4 || tail >= s.size() - i) return false;
        for (size_t k = 1; k <= tail; k++)
            if (((unsigned char)s[i + k] & 0xc0) != 0x80) return false;
        i += tail + 1;
    }
    return true;
}

std::string quoted(const std::string &s, const char *what) {
    if (!valid_utf8(s)) fail(FG_EINVAL, "%s \"%s\" is not valid UTF-8", what, s.c_str());
    std::string q = "\"";
    for (char ch : s) {
        const unsigned char c = (unsigned char)ch;
        if (c == '"' || c == '\\') {
            q += '\\';
            q += ch;
        } else if (c < 0x20) {
            char e[8];
            snprintf(e, sizeof e, "\\u%04x", c);
            q += e;
        } else {
            q += ch;
        }
    }
    return q + "\"";
}

// "[a,b,…]" of the given JSON texts.
std::string list(const std::vector<std::string> &items) {
    std::string s = "[";
    for (size_t i = 0; i < items.size(); i++) s += (i ? "," : "") + items[i];
    return s + "]";
}

std::string vec(const double *x, int n) {
    std::vector<std::string> items;
    for (int i = 0; i < n; i++) items.push_back(num(x[i]));
    return list(items);
}

const int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT, kU8 = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
          kU16 = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, kU32 = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
const int kArrayBuffer = TINYGLTF_TARGET_ARRAY_BUFFER, kElementBuffer = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;

// Sparse indices: the smallest unsigned type that holds `max`.
int sparse_index_type(uint32_t max) { return max <= 0xffu ? kU8 : max <= 0xffffu ? kU16 : kU32; }

// Triangle indices: unsigned short or int (glTF reserves each type's
// largest value for primitive restart; bytes are legal but poorly
// supported).
int triangle_index_type(uint32_t max) { return max < 0xffffu ? kU16 : kU32; }

size_t component_bytes(int ctype) { return ctype == kU8 ? 1 : ctype == kU16 ? 2 : 4; }

void store_index(unsigned char *d, int ctype, uint32_t v) {
    if (ctype == kU8) {
        *d = (unsigned char)v;
    } else if (ctype == kU16) {
        const uint16_t u = (uint16_t)v;
        memcpy(d, &u, 2);
    } else {
        memcpy(d, &v, 4);
    }
}

const char *type_name(int comps) {
    static const char *const names[] = {"", "SCALAR", "VEC2", "VEC3", "VEC4"};
    return names[comps];
}

struct Accessor {
    int view = -1; // -1: no buffer view (zeros, unless sparse)
    int ctype = kFloat;
    size_t count = 0;
    int comps = 1;
    bool bounds = false;
    double lo[4] = {0, 0, 0, 0}, hi[4] = {0, 0, 0, 0};
    size_t sparse_count = 0; // > 0: sparse, with these views
    int sparse_ctype = kU32, sparse_indices = -1, sparse_values = -1;
};

// The binary buffer is a list of pieces, 4-byte aligned as accessors need,
// that point at the caller's arrays wherever they hold the bytes as glTF
// stores them; only what is converted (unit normals, clamped colours,
// short indices, the listed values of a pruned target) is made here.  The
// file is written straight from the pieces, with no copy of the whole.
struct Piece {
    size_t offset, bytes;
    const unsigned char *data;
};

struct BufferView {
    size_t offset, bytes;
    int target; // 0: none
};

// Whether a target moves the vertex with these values (any one non-zero).
bool moves(const float *v) { return v[0] != 0 || v[1] != 0 || v[2] != 0; }

struct Writer {
    std::vector<BufferView> views;
    std::vector<Accessor> accessors;
    std::vector<Piece> pieces;
    size_t size = 0;          // bytes of the binary buffer so far
    std::vector<float> times; // the animation's key times

    std::vector<std::unique_ptr<unsigned char[]>> owned;

    // n bytes of this writer's, not zeroed.
    unsigned char *scratch(size_t n) {
        owned.emplace_back(new unsigned char[n ? n : 1]);
        return owned.back().get();
    }

    int view(size_t bytes, int target, const void *data) {
        size = (size + 3) & ~(size_t)3;
        views.push_back({size, bytes, target});
        pieces.push_back({size, bytes, static_cast<const unsigned char *>(data)});
        size += bytes;
        return (int)views.size() - 1;
    }

    int add(const Accessor &a) {
        accessors.push_back(a);
        return (int)accessors.size() - 1;
    }

    // A float accessor of `count` elements of `comps` components; min/max
    // when asked (POSITION and animation inputs require them).
    int floats(const float *data, size_t count, int comps, bool bounds, int target) {
        Accessor a;
        a.count = count;
        a.comps = comps;
        a.view = view(count * comps * sizeof(float), target, data);
        if (bounds && count) {
            a.bounds = true;
            float lo[4], hi[4];
            for (int c = 0; c < comps; c++) lo[c] = hi[c] = data[c];
            for (size_t i = 1; i < count; i++)
                for (int c = 0; c < comps; c++) {
                    const float x = data[i * comps + c];
                    lo[c] = x < lo[c] ? x : lo[c];
                    hi[c] = x > hi[c] ? x : hi[c];
                }
            std::copy(lo, lo + comps, a.lo);
            std::copy(hi, hi + comps, a.hi);
        }
        return add(a);
    }

    // The entries a sparse accessor lists: entry k of (ix, val) is vertex
    // ix[k] (k when ix is NULL), skipped when `pruned` and its value is zero.
    struct Listed {
        const uint32_t *ix;
        const float *val;
        size_t n;
        bool pruned;
        size_t count = 0;  // entries listed
        uint32_t last = 0; // the last one's vertex
        uint64_t hash = 0; // FNV-1a of their vertices
        int view = -1;     // its index view, once written

        bool lists(size_t k) const { return !pruned || moves(val + 3 * k); }
        uint32_t vertex(size_t k) const { return ix ? ix[k] : (uint32_t)k; }
        // The next listed entry from k on (n: none).
        size_t next(size_t k) const {
            while (k < n && !lists(k)) k++;
            return k;
        }
        void summarise() {
            hash = 14695981039346656037u;
            for (size_t k = next(0); k < n; k = next(k + 1)) {
                count++;
                last = vertex(k);
                hash = (hash ^ last) * 1099511628211u;
            }
        }
        bool same_vertices(const Listed &o) const {
            if (count != o.count || hash != o.hash) return false;
            if (ix && ix == o.ix && count == n && o.count == o.n) return true; // the same array, all listed
            for (size_t a = next(0), b = o.next(0); a < n; a = next(a + 1), b = o.next(b + 1))
                if (vertex(a) != o.vertex(b)) return false;
            return true;
        }
    };
    std::vector<Listed> index_lists; // the sparse index views written so far

    int written(const Listed &l) const {
        for (const Listed &w : index_lists)
            if (w.same_vertices(l)) return w.view;
        return -1;
    }

    // A morph target's VEC3 floats over `count` vertices, n of them given at
    // ix (increasing; NULL: all) with values val (n × 3).  Written sparse
    // when that pays, dense otherwise, and with no data at all when nothing
    // moves (an accessor without a buffer view is zeros).  A sparse one
    // shares the index list of an earlier target that lists the same
    // vertices (a region's shapes move the same ones); given vertices whose
    // values are zero are left out unless keeping them lets it share, or
    // costs less than the indices a later target could share.  min/max
    // cover every vertex, the unlisted ones' zeros too.
    int target_floats(const uint32_t *ix, const float *val, size_t n, size_t count, bool bounds) {
        Accessor a;
        a.count = count;
        a.comps = 3;
        a.bounds = bounds;
        for (size_t k = 0; bounds && k < n; k++)
            for (int c = 0; c < 3; c++) {
                a.lo[c] = std::min(a.lo[c], (double)val[3 * k + c]);
                a.hi[c] = std::max(a.hi[c], (double)val[3 * k + c]);
            }
        Listed moved{ix, val, n, true}, given{ix, val, n, false};
        moved.summarise();
        if (moved.count == 0) return add(a);
        if (!fg_gltf_sparse_pays(moved.count, count)) {
            const void *dense = val; // as given when it lists every vertex
            if (n < count) {
                unsigned char *d = scratch(12 * count);
                memset(d, 0, 12 * count);
                for (size_t k = 0; k < n; k++) memcpy(d + 12 * (size_t)ix[k], val + 3 * k, 12);
                dense = d;
            }
            a.view = view(12 * count, kArrayBuffer, dense);
            return add(a);
        }
        given.summarise();
        Listed l = moved;
        int shared = ix ? written(given) : -1;
        if (shared >= 0) l = given;
        else if ((shared = written(moved)) < 0 && ix && (given.count - moved.count) * 12 <= given.count * 2)
            l = given; // its zeros cost no more than the indices a later target may share
        const int ctype = sparse_index_type(l.last);
        const size_t isz = component_bytes(ctype);
        l.view = shared;
        if (l.view < 0) {
            const void *indices = ix;
            if (!ix || ctype != kU32 || l.count < n) {
                unsigned char *d = scratch(l.count * isz);
                for (size_t k = l.next(0), i = 0; k < n; k = l.next(k + 1), i++)
                    store_index(d + i * isz, ctype, l.vertex(k));
                indices = d;
            }
            l.view = view(l.count * isz, 0, indices);
            index_lists.push_back(l);
        }
        const void *values = val;
        if (l.count < n) {
            unsigned char *d = scratch(12 * l.count);
            for (size_t k = l.next(0), i = 0; k < n; k = l.next(k + 1), i++) memcpy(d + 12 * i, val + 3 * k, 12);
            values = d;
        }
        a.sparse_count = l.count;
        a.sparse_ctype = ctype;
        a.sparse_indices = l.view;
        a.sparse_values = view(12 * l.count, 0, values);
        return add(a);
    }

    // The triangle indices, in the smallest type that holds them.
    int indices(const uint32_t *idx, size_t n, size_t vertex_count) {
        const int ctype = triangle_index_type((uint32_t)(vertex_count - 1));
        const size_t isz = component_bytes(ctype);
        Accessor a;
        a.ctype = ctype;
        a.count = n;
        const void *data = idx;
        if (ctype != kU32) {
            unsigned char *d = scratch(n * isz);
            for (size_t i = 0; i < n; i++) store_index(d + isz * i, ctype, idx[i]);
            data = d;
        }
        a.view = view(n * isz, kElementBuffer, data);
        return add(a);
    }

    // The buffer as pieces to write, the gaps and the end (to `padded`
    // bytes) filled with zeros.
    void append_to(std::vector<iovec> &out, size_t padded) const {
        static const unsigned char zeros[4] = {0, 0, 0, 0};
        size_t at = 0;
        for (const Piece &p : pieces) {
            if (p.offset > at) out.push_back({(void *)zeros, p.offset - at});
            if (p.bytes) out.push_back({(void *)p.data, p.bytes});
            at = p.offset + p.bytes;
        }
        if (padded > at) out.push_back({(void *)zeros, padded - at});
    }

    std::string accessors_json() const {
        std::vector<std::string> items;
        for (const Accessor &a : accessors) {
            std::string s = "{";
            if (a.view >= 0) s += "\"bufferView\":" + std::to_string(a.view) + ",";
            s += "\"componentType\":" + std::to_string(a.ctype) + ",\"count\":" + num(a.count) + ",\"type\":\"" +
                 type_name(a.comps) + "\"";
            if (a.bounds) s += ",\"min\":" + vec(a.lo, a.comps) + ",\"max\":" + vec(a.hi, a.comps);
            if (a.sparse_count)
                s += ",\"sparse\":{\"count\":" + num(a.sparse_count) + ",\"indices\":{\"bufferView\":" +
                     std::to_string(a.sparse_indices) + ",\"componentType\":" + std::to_string(a.sparse_ctype) +
                     "},\"values\":{\"bufferView\":" + std::to_string(a.sparse_values) + "}}";
            items.push_back(s + "}");
        }
        return list(items);
    }

    std::string views_json() const {
        std::vector<std::string> items;
        for (const BufferView &v : views) {
            std::string s = "{\"buffer\":0,\"byteOffset\":" + num(v.offset) + ",\"byteLength\":" + num(v.bytes);
            if (v.target) s += ",\"target\":" + std::to_string(v.target);
            items.push_back(s + "}");
        }
        return list(items);
    }
};

void check_finite(const float *p, size_t n, const char *what) {
    for (size_t i = 0; i < n; i++)
        if (!std::isfinite(p[i])) fail(FG_EINVAL, "%s[%zu] is not finite", what, i);
}

// Target j's positions (normals: its normal deltas) as given: dense, or
// sparse, or neither (NULL both).
void target_of(const fg_gltf_scene *s, size_t j, bool normal, const float **dense, const fg_gltf_sparse **sparse) {
    const float *const *d = normal ? s->target_normals : s->targets;
    const fg_gltf_sparse *sp = normal ? s->sparse_normals : s->sparse_targets;
    *dense = d ? d[j] : nullptr;
    *sparse = !*dense && sp ? &sp[j] : nullptr;
}

bool has_target(const fg_gltf_scene *s, size_t j, bool normal) {
    const float *dense;
    const fg_gltf_sparse *sp;
    target_of(s, j, normal, &dense, &sp);
    return dense || sp;
}

// A target's values are finite, and a sparse one's indices increasing
// vertex numbers (as a sparse accessor requires); messages index the
// dense V × 3 array either way.
void check_target(const fg_gltf_scene *s, size_t j, bool normal) {
    const float *dense;
    const fg_gltf_sparse *sp;
    target_of(s, j, normal, &dense, &sp);
    char what[48];
    snprintf(what, sizeof what, "%s[%zu]", normal ? "target_normals" : "targets", j);
    const size_t V = s->vertex_count;
    if (dense) return check_finite(dense, 3 * V, what);
    if (!sp) return;
    if (sp->count && (!sp->indices || !sp->values)) fail(FG_EINVAL, "%s: sparse without data", what);
    for (size_t k = 0; k < sp->count; k++) {
        const uint32_t v = sp->indices[k];
        if (v >= V || (k && v <= sp->indices[k - 1]))
            fail(FG_EINVAL, "%s: sparse index %zu (vertex %u) is not increasing below %zu", what, k, v, V);
        for (int c = 0; c < 3; c++)
            if (!std::isfinite(sp->values[3 * k + c]))
                fail(FG_EINVAL, "%s[%zu] is not finite", what, 3 * (size_t)v + c);
    }
}

void check_scene(const fg_gltf_scene *s) {
    const size_t V = s->vertex_count, T = s->triangle_count, J = s->target_count;
    if (V == 0 || !s->positions) fail(FG_EINVAL, "the mesh has no vertices");
    if (T == 0 || !s->indices) fail(FG_EINVAL, "the mesh has no triangles");
    if (V > UINT32_MAX / 3 || T > SIZE_MAX / 12) fail(FG_EINVAL, "the mesh is too large");
    for (size_t i = 0; i < 3 * T; i++)
        if (s->indices[i] >= V) fail(FG_EINVAL, "triangle %zu uses vertex %u of %zu", i / 3, s->indices[i], V);
    check_finite(s->positions, 3 * V, "positions");
    if (s->uvs) check_finite(s->uvs, 2 * V, "uvs");
    if (!(s->node_scale >= 0) || !std::isfinite(s->node_scale)) fail(FG_EINVAL, "bad node scale %g", s->node_scale);
    if (s->pose_rotation && (s->frames == 0 || !(s->fps > 0) || !std::isfinite(s->fps)))
        fail(FG_EINVAL, "a head pose needs frames at a positive frame rate");
    if (s->pose_rotation) {
        if (!s->pose_translation) fail(FG_EINVAL, "a head pose without translation");
        check_finite(s->pose_rotation, 4 * s->frames, "pose rotation");
        check_finite(s->pose_translation, 3 * s->frames, "pose translation");
    }
    if (!J) return;
    if ((!s->targets && !s->sparse_targets) || !s->weights) fail(FG_EINVAL, "morph targets without data");
    if (s->frames == 0) fail(FG_EINVAL, "the motion has no frames (zero-length clip)");
    if (!(s->fps > 0) || !std::isfinite(s->fps)) fail(FG_EINVAL, "bad frame rate %g", s->fps);
    for (size_t j = 0; j < J; j++) {
        if (!has_target(s, j, false)) fail(FG_EINVAL, "morph target %zu has no data", j);
        check_target(s, j, false);
        check_target(s, j, true);
    }
    check_finite(s->weights, s->frames * J, "weights");
}

// Target j's POSITION (or NORMAL) accessor.  min/max only for POSITION,
// where glTF requires them.
int target_accessor(Writer &w, const fg_gltf_scene *s, size_t j, bool normal) {
    const float *dense;
    const fg_gltf_sparse *sp;
    target_of(s, j, normal, &dense, &sp);
    const size_t V = s->vertex_count;
    if (dense) return w.target_floats(nullptr, dense, V, V, !normal);
    return w.target_floats(sp->indices, sp->values, sp->count, V, !normal);
}

// "{sampler, target}" of one animation channel on node 0.
std::string channel(size_t sampler, const char *path) {
    return "{\"sampler\":" + num(sampler) + ",\"target\":{\"node\":0,\"path\":\"" + path + "\"}}";
}

std::string sampler(int input, int output) {
    return "{\"input\":" + std::to_string(input) + ",\"output\":" + std::to_string(output) +
           ",\"interpolation\":\"LINEAR\"}";
}

// One LINEAR key per frame at time f / fps: the weights and, with a pose,
// the node's rotation and translation, so a viewer moves the head exactly
// as the renderer does (LINEAR slerps between keys; at the keys it is
// exact).
std::string animation(Writer &w, const fg_gltf_scene *s, const std::string &name) {
    const size_t F = s->frames, J = s->target_count;
    w.times.resize(F);
    for (size_t f = 0; f < F; f++) w.times[f] = (float)((double)f / s->fps);
    for (size_t f = 1; f < F; f++)
        if (!(w.times[f] > w.times[f - 1]))
            fail(FG_EINVAL, "%zu frames at %g fps do not give increasing float times", F, s->fps);
    const int input = w.floats(w.times.data(), F, 1, true, 0);
    std::vector<std::string> samplers, channels;
    if (J) {
        channels.push_back(channel(samplers.size(), "weights"));
        samplers.push_back(sampler(input, w.floats(s->weights, F * J, 1, false, 0)));
    }
    if (s->pose_rotation) {
        channels.push_back(channel(samplers.size(), "rotation"));
        samplers.push_back(sampler(input, w.floats(s->pose_rotation, F, 4, false, 0)));
        channels.push_back(channel(samplers.size(), "translation"));
        samplers.push_back(sampler(input, w.floats(s->pose_translation, F, 3, false, 0)));
    }
    return "{\"name\":" + name + ",\"samplers\":" + list(samplers) + ",\"channels\":" + list(channels) + "}";
}

void build(const fg_gltf_scene *s, Writer &w, std::string &json) {
    const size_t V = s->vertex_count, T = s->triangle_count, J = s->target_count;
    check_scene(s);
    const std::string name = quoted(s->name && *s->name ? s->name : "face", "the mesh name");

    std::string attributes = "\"POSITION\":" + std::to_string(w.floats(s->positions, V, 3, true, kArrayBuffer));
    if (s->normals) {
        // The validator requires unit normals; a degenerate one becomes +z.
        float *n = reinterpret_cast<float *>(w.scratch(12 * V));
        for (size_t i = 0; i < V; i++) {
            const float *v = s->normals + 3 * i;
            float *u = n + 3 * i;
            double l = std::sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
            u[0] = u[1] = 0, u[2] = 1;
            if (l > 1e-12 && std::isfinite(l))
                for (int c = 0; c < 3; c++) u[c] = (float)(v[c] / l);
        }
        attributes += ",\"NORMAL\":" + std::to_string(w.floats(n, V, 3, false, kArrayBuffer));
    }
    if (s->uvs) attributes += ",\"TEXCOORD_0\":" + std::to_string(w.floats(s->uvs, V, 2, false, kArrayBuffer));
    if (s->colors) {
        float *c = reinterpret_cast<float *>(w.scratch(12 * V));
        for (size_t i = 0; i < 3 * V; i++) {
            const float x = s->colors[i];
            c[i] = std::isfinite(x) ? std::fmin(1.f, std::fmax(0.f, x)) : 0.f;
        }
        attributes += ",\"COLOR_0\":" + std::to_string(w.floats(c, V, 3, false, kArrayBuffer));
    }
    const int indices = w.indices(s->indices, 3 * T, V);

    std::vector<std::string> targets, names, rest_weights;
    for (size_t j = 0; j < J; j++) {
        std::string t = "{\"POSITION\":" + std::to_string(target_accessor(w, s, j, false));
        if (s->normals && has_target(s, j, true)) t += ",\"NORMAL\":" + std::to_string(target_accessor(w, s, j, true));
        targets.push_back(t + "}");
        char fallback[32];
        snprintf(fallback, sizeof fallback, "target%zu", j);
        names.push_back(quoted(s->target_names && s->target_names[j] ? s->target_names[j] : fallback, "a target name"));
        rest_weights.push_back(num((double)s->weights[j])); // rest weights = frame 0
    }

    // Vertex colours carry the look (skin, lips, eyes); the material only
    // makes the surface a matte dielectric instead of glTF's default metal.
    std::string mesh = "{\"name\":" + name + ",\"primitives\":[{\"attributes\":{" + attributes +
                       "},\"indices\":" + std::to_string(indices) + ",\"material\":0,\"mode\":4";
    if (J) mesh += ",\"targets\":" + list(targets);
    mesh += "}]";
    if (J) mesh += ",\"weights\":" + list(rest_weights) + ",\"extras\":{\"targetNames\":" + list(names) + "}";
    mesh += "}";

    std::string node = "{\"name\":" + name + ",\"mesh\":0";
    if (s->node_scale > 0 && s->node_scale != 1) {
        const double k[3] = {s->node_scale, s->node_scale, s->node_scale};
        node += ",\"scale\":" + vec(k, 3);
    }
    node += "}";

    std::string animations;
    if (J || s->pose_rotation) animations = ",\"animations\":[" + animation(w, s, name) + "]";

    json = "{\"asset\":{\"generator\":\"facegraph fg.export.gltf/1\",\"version\":\"2.0\"},\"scene\":0,"
           "\"scenes\":[{\"name\":" + name + ",\"nodes\":[0]}],\"nodes\":[" + node + "],\"meshes\":[" + mesh +
           "],\"materials\":[{\"name\":\"skin\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[1,1,1,1],"
           "\"metallicFactor\":0,\"roughnessFactor\":0.6}}],\"accessors\":" + w.accessors_json() +
           ",\"bufferViews\":" + w.views_json() + animations;
    // The caller closes the object after adding the buffer.
}

void put_u32(unsigned char *d, uint32_t v) {
    for (int k = 0; k < 4; k++) d[k] = (unsigned char)(v >> (8 * k));
}

// The file as pieces to write in order: `head` owns the bytes made here
// (headers and JSON), the rest point into the writer and the caller's arrays.
struct Output {
    std::string head;
    std::vector<iovec> pieces;
};

// GLB (glTF 2.0 binary container): a 12-byte header, a JSON chunk padded
// with spaces and a BIN chunk padded with zeros, lengths little-endian.
void glb(const Writer &w, std::string json, Output &out) {
    json += ",\"buffers\":[{\"byteLength\":" + num(w.size) + "}]}";
    while (json.size() % 4) json += ' ';
    const size_t bin = (w.size + 3) & ~(size_t)3;
    const size_t total = 12 + 8 + json.size() + 8 + bin;
    if (total > UINT32_MAX) fail(FG_EINVAL, "the file would exceed the 4 GB limit of .glb");
    unsigned char h[20];
    memcpy(h, "glTF", 4);
    put_u32(h + 4, 2);
    put_u32(h + 8, (uint32_t)total);
    put_u32(h + 12, (uint32_t)json.size());
    memcpy(h + 16, "JSON", 4);
    unsigned char b[8];
    put_u32(b, (uint32_t)bin);
    memcpy(b + 4, "BIN\0", 4);
    out.head.assign(reinterpret_cast<const char *>(h), 20);
    out.head += json;
    out.head.append(reinterpret_cast<const char *>(b), 8);
    out.pieces.push_back({(void *)out.head.data(), out.head.size()});
    w.append_to(out.pieces, bin);
}

std::string base64(const unsigned char *p, size_t n) {
    static const char digits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string s;
    s.reserve((n + 2) / 3 * 4);
    for (size_t i = 0; i < n; i += 3) {
        const uint32_t v =
            (uint32_t)p[i] << 16 | (i + 1 < n ? (uint32_t)p[i + 1] << 8 : 0) | (i + 2 < n ? p[i + 2] : 0);
        s += digits[v >> 18];
        s += digits[(v >> 12) & 63];
        s += i + 1 < n ? digits[(v >> 6) & 63] : '=';
        s += i + 2 < n ? digits[v & 63] : '=';
    }
    return s;
}

// .gltf: the buffer embedded as a base64 data URI.
void gltf_text(const Writer &w, std::string json, Output &out) {
    std::vector<iovec> parts;
    w.append_to(parts, w.size);
    std::string bin;
    bin.reserve(w.size);
    for (const iovec &v : parts) bin.append(static_cast<const char *>(v.iov_base), v.iov_len);
    json += ",\"buffers\":[{\"byteLength\":" + num(w.size) + ",\"uri\":\"data:application/octet-stream;base64," +
            base64(reinterpret_cast<const unsigned char *>(bin.data()), bin.size()) + "\"}]}";
    out.head = std::move(json);
    out.pieces.push_back({(void *)out.head.data(), out.head.size()});
}

// Write every piece to fd, IOV_MAX at a time, resuming after short writes.
void write_all(int fd, std::vector<iovec> v) {
    size_t i = 0;
    while (i < v.size()) {
        ssize_t n = writev(fd, &v[i], (int)std::min(v.size() - i, (size_t)IOV_MAX));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) fail(FG_EIO, "write error: %s", n < 0 ? strerror(errno) : "nothing written");
        size_t done = (size_t)n;
        while (i < v.size() && done >= v[i].iov_len) done -= v[i++].iov_len;
        if (done) {
            v[i].iov_base = static_cast<char *>(v[i].iov_base) + done;
            v[i].iov_len -= done;
        }
    }
}

// Build `scene` and write it to fd.
void write_scene(const fg_gltf_scene *scene, int binary, int fd) {
    Writer w;
    std::string json;
    build(scene, w, json);
    Output out;
    if (binary) glb(w, std::move(json), out);
    else gltf_text(w, std::move(json), out);
    write_all(fd, std::move(out.pieces));
}

// Report a failure as "<name>: <message>" in err.
int report(const char *name, char *err, size_t err_size, const std::function<int()> &body) {
    if (err && err_size) err[0] = 0;
    try {
        return body();
    } catch (const Fail &f) {
        if (err && err_size) snprintf(err, err_size, "%s: %s", name, f.msg.c_str());
        return f.code;
    } catch (const std::bad_alloc &) {
        if (err && err_size) snprintf(err, err_size, "%s: out of memory", name);
        return FG_ENOMEM;
    } catch (...) {
        if (err && err_size) snprintf(err, err_size, "%s: glTF writer failed", name);
        return FG_EINTERNAL;
    }
}

} // namespace

extern "C" int fg_gltf_sparse_pays(size_t moved, size_t vertex_count) {
    const size_t index_bytes = vertex_count <= 0x100 ? 1 : vertex_count <= 0x10000 ? 2 : 4;
    return moved > 0 && moved * (index_bytes + 12) * 4 < vertex_count * 12 * 3;
}

extern "C" int fg_gltf_write(const fg_gltf_scene *scene, const char *path, int binary, char *err,
                             size_t err_size) {
    // Through lib/sys: a temporary file beside path, renamed into place.
    fg_files_out file;
    char why[512];
    if (fg_files_begin(&file, path, 0666, why, sizeof why)) {
        if (err && err_size) snprintf(err, err_size, "%s", why);
        return FG_EIO;
    }
    int rc = report(path, err, err_size, [&] {
        write_scene(scene, binary, fileno(file.f));
        return 0;
    });
    if (rc) {
        fg_files_abort(&file);
        return rc;
    }
    if (fg_files_commit(&file, 0, why, sizeof why)) {
        if (err && err_size) snprintf(err, err_size, "%s", why);
        return FG_EIO;
    }
    return 0;
}

extern "C" int fg_gltf_write_fd(const fg_gltf_scene *scene, int fd, int binary, const char *name, char *err,
                                size_t err_size) {
    return report(name, err, err_size, [&] {
        write_scene(scene, binary, fd);
        return 0;
    });
}
