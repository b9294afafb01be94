// fg_gltf.cc — the glTF reader: tinygltf behind the C interface of
// fg_gltf.h.  No exception or C++ type crosses that interface.  The writer
// is C (fg_gltf_write.c), so plugins that only write load no C++.
#include "fg_gltf.h"

#include <cjson/cJSON.h>
#include <facegraph/fg_file.h>
#include <facegraph/plugin.h>
#include <tiny_gltf.h>  // implementation lives in libtinygltf.so
#include <climits>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <algorithm>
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
