/* gltf_check.c - structural validation of glTF 2.0 (.gltf JSON, .glb) before
 * it reaches assimp, whose glTF importer (5.2) trusts the file: it reads
 * accessors past their buffer views and indices past the vertices. Checked
 * here: the GLB container (header, chunk lengths), buffers against the bytes
 * there are (the BIN chunk or a base64 data URI; external files by size when
 * loading from a path), buffer views inside their buffers, accessors inside
 * their views (offset + stride (count - 1) + element size), no sparse
 * accessors, and index values below the vertex count of their primitive. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "core/limits.h"
#include "mesh/mesh.h"

/* One stage's failure: the line, DSP_ERR_FORMAT. */
#define FAIL(...) return dsp__fail(g->err, g->n, DSP_ERR_FORMAT, __VA_ARGS__)

typedef struct buffer_bytes { const unsigned char *data; uint64_t size; unsigned char *owned; } buffer_bytes;

static int b64(int c)
{
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : c == '/' ? 63 : -1;
}

/* Decodes a buffer's data URI: "data:" and one of the two media types
 * glTF 2.0 allows for buffers, ";base64," and base64; NULL otherwise (assimp
 * 5.2 leaks on other media types: a fuzz regression). */
static unsigned char *decode_data_uri(const char *uri, uint64_t *size)
{
    static const char *const heads[] = {"data:application/octet-stream;base64,",
                                        "data:application/gltf-buffer;base64,"};
    const char *p = NULL;
    for (int k = 0; k < 2 && !p; k++)
        if (!strncmp(uri, heads[k], strlen(heads[k]))) p = uri + strlen(heads[k]);
    if (!p) return NULL;
    size_t len = strlen(p);
    unsigned char *out = malloc(len / 4 * 3 + 3);
    if (!out) return NULL;
    uint64_t k = 0;
    unsigned acc = 0;
    int bits = 0;
    for (; *p && *p != '='; p++) {
        int v = b64((unsigned char)*p);
        if (v < 0) { free(out); return NULL; }
        acc = (acc << 6) | (unsigned)v;
        bits += 6;
        if (bits >= 8) { bits -= 8; out[k++] = (unsigned char)(acc >> bits); }
    }
    *size = k;
    return out;
}

/* An integer member (every number glTF's structure has is one); dflt when
 * absent. Fractions, values beyond +-2^40 and NaN read as -1, so every later
 * cast to an integer is defined and exact, and every range test fails on
 * them. */
static double num(const cJSON *o, const char *key, double dflt)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
    if (!cJSON_IsNumber(v)) return dflt;
    double d = v->valuedouble;
    return d == d && d > -1099511627776.0 && d < 1099511627776.0 && d == floor(d) ? d : -1;
}

/* A member that must be a small non-negative integer: -1 otherwise. */
static int inum(const cJSON *o, const char *key, int dflt)
{
    double d = num(o, key, dflt);
    return d >= 0 && d <= 2147483647.0 ? (int)d : -1;
}

/* The items of a JSON array as a table: cJSON arrays are linked lists, so
 * indexing one is linear, and a file of many items made every lookup loop
 * quadratic. at() is NULL out of range, as cJSON_GetArrayItem is. */
typedef struct table { const cJSON **item; int n; } table;

static int make_table(const cJSON *arr, table *t)
{
    t->n = 0;
    for (const cJSON *c = cJSON_IsArray(arr) ? arr->child : NULL; c; c = c->next) t->n++;
    t->item = malloc(sizeof *t->item * (size_t)(t->n + 1));
    if (!t->item) return 0;
    int k = 0;
    for (const cJSON *c = cJSON_IsArray(arr) ? arr->child : NULL; c; c = c->next) t->item[k++] = c;
    return 1;
}

static const cJSON *at(const table *t, double i) { return i >= 0 && i < t->n ? t->item[(int)i] : NULL; }

static int components(const char *type)
{
    static const char *const names[] = {"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"};
    static const int counts[] = {1, 2, 3, 4, 4, 9, 16};
    for (int i = 0; i < 7; i++) if (!strcmp(type, names[i])) return counts[i];
    return 0;
}

static int component_size(int ct)
{
    return ct == 5120 || ct == 5121 ? 1 : ct == 5122 || ct == 5123 ? 2 : ct == 5125 || ct == 5126 ? 4 : 0;
}

/* The file as the stages below read it. */
typedef struct gltf {
    const char *name;
    char *err;
    size_t n;
    const unsigned char *json, *bin;   /* the JSON text; a GLB's binary chunk or NULL */
    uint64_t json_len, bin_len;
    cJSON *root;
    table buffers, views, accessors, meshes, nodes;
    buffer_bytes *bufs;                /* one per buffer: its bytes (or only its size: an external file) */
} gltf;

/* A GLB container: its JSON and binary chunks; anything else is JSON. */
static dsp_result split_glb(gltf *g, const unsigned char *data, size_t size)
{
    g->json = data;
    g->json_len = size;
    if (size < 4 || memcmp(data, "glTF", 4)) return DSP_OK;
    if (size < 20) FAIL("%s: truncated GLB header", g->name);
    uint32_t total, jl, jt;
    memcpy(&total, data + 8, 4); memcpy(&jl, data + 12, 4); memcpy(&jt, data + 16, 4);
    if (total > size || total < 20 || jt != 0x4e4f534au || (uint64_t)jl > total - 20)
        FAIL("%s: corrupt GLB container", g->name);
    g->json = data + 20;
    g->json_len = jl;
    uint64_t at = 20 + (uint64_t)jl;
    if (at + 8 <= total) {
        uint32_t bl, bt;
        memcpy(&bl, data + at, 4); memcpy(&bt, data + at + 4, 4);
        if (bt == 0x004e4942u) {
            if ((uint64_t)bl > total - at - 8) FAIL("%s: GLB binary chunk runs past the file", g->name);
            g->bin = data + at + 8;
            g->bin_len = bl;
        }
    }
    return DSP_OK;
}

/* Each buffer against the bytes there are: the BIN chunk, a data URI, or an
 * external file beside the document (by its size). */
static dsp_result check_buffers(gltf *g, const char *dir)
{
    double total = 0;   /* assimp reads every buffer whole, whatever the accessors use */
    for (int i = 0; i < g->buffers.n; i++) {
        const cJSON *b = at(&g->buffers, i);
        buffer_bytes *bb = &g->bufs[i];
        double len = num(b, "byteLength", -1);
        const cJSON *uri = cJSON_GetObjectItemCaseSensitive(b, "uri");
        if (!(len >= 0 && len <= 4e9)) FAIL("%s: buffer %d has no valid byteLength", g->name, i);
        if (!cJSON_IsString(uri)) {
            if (i != 0 || !g->bin) FAIL("%s: buffer %d has no data", g->name, i);
            bb->data = g->bin;
            bb->size = g->bin_len;
        } else if (!strncmp(uri->valuestring, "data:", 5)) {
            bb->owned = decode_data_uri(uri->valuestring, &bb->size);
            if (!bb->owned) FAIL("%s: buffer %d: bad data URI", g->name, i);
            bb->data = bb->owned;
        } else {
            struct stat st;
            char path[4096];
            if (!dir || strstr(uri->valuestring, "..") || strchr(uri->valuestring, '%'))
                FAIL("%s: buffer %d: external file \"%s\" not allowed here", g->name, i, uri->valuestring);
            snprintf(path, sizeof path, "%s/%s", dir, uri->valuestring);
            if (stat(path, &st) != 0) FAIL("%s: buffer %d: cannot find %s", g->name, i, path);
            if (!S_ISREG(st.st_mode)) FAIL("%s: buffer %d: %s is not a regular file", g->name, i, path);
            bb->size = (uint64_t)st.st_size;   /* data not read: the index check skips it */
        }
        if ((uint64_t)len > bb->size)
            FAIL("%s: buffer %d claims %.0f bytes, has %llu", g->name, i, len, (unsigned long long)bb->size);
        bb->size = (uint64_t)len;
        total += len;
    }
    if (total > (double)DSP__MAX_MESH_FILE_BYTES || !dsp__fits_memory((uint64_t)total))
        return dsp__fail(g->err, g->n, DSP_ERR_TOO_LARGE, "%s: its buffers hold %.0f MB, above the %.0f MB a mesh "
                         "may read or the memory budget", g->name, total / 1048576.0,
                         (double)DSP__MAX_MESH_FILE_BYTES / 1048576.0);
    return DSP_OK;
}

/* Buffer views inside their buffers, accessors inside their views. */
static dsp_result check_views_and_accessors(gltf *g)
{
    for (int i = 0; i < g->views.n; i++) {
        const cJSON *v = at(&g->views, i);
        double b = num(v, "buffer", -1), off = num(v, "byteOffset", 0), len = num(v, "byteLength", -1);
        double stride = num(v, "byteStride", 0);
        if (!(b >= 0 && b < g->buffers.n) || !(off >= 0) || !(len >= 0) ||
            off + len > (double)g->bufs[(int)b].size || (stride != 0 && !(stride >= 4 && stride <= 252)))
            FAIL("%s: buffer view %d is outside its buffer", g->name, i);
    }
    for (int i = 0; i < g->accessors.n; i++) {
        const cJSON *a = at(&g->accessors, i), *type = cJSON_GetObjectItemCaseSensitive(a, "type");
        if (cJSON_GetObjectItemCaseSensitive(a, "sparse")) FAIL("%s: sparse accessors are not supported", g->name);
        double view = num(a, "bufferView", -1), off = num(a, "byteOffset", 0), count = num(a, "count", -1);
        int ct = inum(a, "componentType", 0), comps = cJSON_IsString(type) ? components(type->valuestring) : 0;
        if (!(count >= 0 && count <= 1e9) || !comps || !component_size(ct) || !(off >= 0))
            FAIL("%s: accessor %d is malformed", g->name, i);
        if (view < 0) continue;   /* all zeros: no bytes read */
        if (!(view < g->views.n)) FAIL("%s: accessor %d names no buffer view", g->name, i);
        const cJSON *v = at(&g->views, view);
        double elem = comps * component_size(ct), stride = num(v, "byteStride", 0);
        if (stride == 0) stride = elem;
        if (count > 0 && off + stride * (count - 1) + elem > num(v, "byteLength", 0))
            FAIL("%s: accessor %d reads past its buffer view", g->name, i);
    }
    return DSP_OK;
}

/* Index values below the vertex count of their primitive. */
static dsp_result check_indices(gltf *g)
{
    const int nacc = g->accessors.n;
    for (int m = 0; m < g->meshes.n; m++) {
        const cJSON *prims = cJSON_GetObjectItemCaseSensitive(at(&g->meshes, m), "primitives"), *pr;
        cJSON_ArrayForEach(pr, prims) {
            const cJSON *attrs = cJSON_GetObjectItemCaseSensitive(pr, "attributes");
            double pos = num(attrs, "POSITION", -1), ind = num(pr, "indices", -1);
            if (!(pos >= 0 && pos < nacc)) FAIL("%s: a primitive has no POSITION accessor", g->name);
            for (const cJSON *ref = attrs ? attrs->child : NULL; ref; ref = ref->next)
                if (!cJSON_IsNumber(ref) || !(ref->valuedouble >= 0 && ref->valuedouble < nacc))
                    FAIL("%s: a primitive names a missing accessor", g->name);
            if (ind < 0) continue;
            if (!(ind < nacc)) FAIL("%s: a primitive names a missing index accessor", g->name);
            double vcount = num(at(&g->accessors, pos), "count", 0);
            const cJSON *a = at(&g->accessors, ind);
            int ct = inum(a, "componentType", 0), cs = component_size(ct);
            double view = num(a, "bufferView", -1), count = num(a, "count", 0), off = num(a, "byteOffset", 0);
            if (view < 0 || (ct != 5121 && ct != 5123 && ct != 5125)) FAIL("%s: bad index accessor", g->name);
            const cJSON *v = at(&g->views, view);
            const buffer_bytes *bb = &g->bufs[inum(v, "buffer", 0)];
            if (!bb->data) continue;   /* an external file: assimp reads it; its size was checked */
            double stride = num(v, "byteStride", 0);
            if (stride == 0) stride = cs;
            const unsigned char *base = bb->data + (size_t)num(v, "byteOffset", 0) + (size_t)off;
            for (double k = 0; k < count; k++) {
                const unsigned char *q = base + (size_t)(k * stride);
                uint32_t idx = cs == 1 ? q[0] : cs == 2 ? (uint32_t)(q[0] | q[1] << 8)
                                                        : (uint32_t)q[0] | (uint32_t)q[1] << 8 |
                                                          (uint32_t)q[2] << 16 | (uint32_t)q[3] << 24;
                if ((double)idx >= vcount) FAIL("%s: index %u is past the %.0f vertices", g->name, idx, vcount);
            }
        }
    }
    return DSP_OK;
}

/* Nodes: assimp copies a mesh once per node that instances it, so the
 * hierarchy must be the tree glTF requires (a node is the child of one
 * node at most, children in range: then no node is reached twice and no
 * chain of parents is a loop), and the copies must fit the budget.
 * parented: one zeroed byte a node, the caller's. */
static dsp_result check_nodes(gltf *g, uint8_t *parented)
{
    const int nnodes = g->nodes.n;
    double instanced = 0;
    for (int i = 0; i < nnodes; i++) {
        const cJSON *node = at(&g->nodes, i), *kids = cJSON_GetObjectItemCaseSensitive(node, "children"), *c;
        cJSON_ArrayForEach(c, kids) {
            double ci = cJSON_IsNumber(c) && c->valuedouble == floor(c->valuedouble) ? c->valuedouble : -1;
            if (!(ci >= 0 && ci < nnodes) || ci == i || parented[(int)ci]++)
                FAIL("%s: node %d: its children are not a tree (glTF nodes have one parent at most)", g->name, i);
        }
        double mesh = num(node, "mesh", -1);
        if (mesh < 0) continue;
        if (!(mesh < g->meshes.n)) FAIL("%s: node %d names a missing mesh", g->name, i);
        const cJSON *prims = cJSON_GetObjectItemCaseSensitive(at(&g->meshes, mesh), "primitives"), *pr;
        cJSON_ArrayForEach(pr, prims) {
            double pos = num(cJSON_GetObjectItemCaseSensitive(pr, "attributes"), "POSITION", -1);
            double ind = num(pr, "indices", -1);
            instanced += 96.0 * num(at(&g->accessors, pos), "count", 0);
            if (ind >= 0) instanced += 8.0 * num(at(&g->accessors, ind), "count", 0);
        }
    }
    /* the roots of every scene have no parent: with one parent at most
     * elsewhere, no loop of nodes is then reachable from a root */
    const cJSON *scenes = cJSON_GetObjectItemCaseSensitive(g->root, "scenes"), *scene;
    int s = 0;
    cJSON_ArrayForEach(scene, scenes) {
        const cJSON *roots = cJSON_GetObjectItemCaseSensitive(scene, "nodes"), *c;
        s++;
        cJSON_ArrayForEach(c, roots) {
            double ci = cJSON_IsNumber(c) && c->valuedouble == floor(c->valuedouble) ? c->valuedouble : -1;
            if (!(ci >= 0 && ci < nnodes) || parented[(int)ci])
                FAIL("%s: scene %d: a root node is missing or has a parent", g->name, s - 1);
        }
    }
    if (instanced > 1.8e19 || !dsp__fits_memory((uint64_t)instanced))
        return dsp__fail(g->err, g->n, DSP_ERR_TOO_LARGE, "%s: its nodes instance meshes over the memory budget "
                         "(%.0f MB)", g->name, instanced / 1048576.0);
    return DSP_OK;
}

dsp_result dsp__gltf_check(const unsigned char *data, size_t size, const char *dir, const char *name,
                           char *err, size_t n)
{
    gltf g = {.name = name, .err = err, .n = n};
    uint8_t *parented = NULL;
    dsp_result r = split_glb(&g, data, size);
    if (r != DSP_OK) return r;
    if (!(g.root = cJSON_ParseWithLength((const char *)g.json, (size_t)g.json_len)))
        return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: glTF JSON does not parse", name);
    if (!make_table(cJSON_GetObjectItemCaseSensitive(g.root, "buffers"), &g.buffers) ||
        !make_table(cJSON_GetObjectItemCaseSensitive(g.root, "bufferViews"), &g.views) ||
        !make_table(cJSON_GetObjectItemCaseSensitive(g.root, "accessors"), &g.accessors) ||
        !make_table(cJSON_GetObjectItemCaseSensitive(g.root, "meshes"), &g.meshes) ||
        !make_table(cJSON_GetObjectItemCaseSensitive(g.root, "nodes"), &g.nodes) ||
        !(g.bufs = calloc((size_t)g.buffers.n + 1, sizeof *g.bufs)) ||
        !(parented = calloc((size_t)g.nodes.n + 1, 1))) {
        r = dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", name);
    } else if ((r = check_buffers(&g, dir)) == DSP_OK && (r = check_views_and_accessors(&g)) == DSP_OK &&
               (r = check_indices(&g)) == DSP_OK) {
        r = check_nodes(&g, parented);
    }
    for (int i = 0; g.bufs && i < g.buffers.n; i++) free(g.bufs[i].owned);
    free(g.bufs);
    free(parented);
    free(g.buffers.item); free(g.views.item); free(g.accessors.item); free(g.meshes.item); free(g.nodes.item);
    cJSON_Delete(g.root);
    return r;
}
