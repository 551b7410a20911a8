/* mesh_write.c - OBJ (text), binary little-endian PLY, binary STL and glTF
 * 2.0 binary (.glb) writers, and dsp_mesh_write(). Each writer makes passes
 * over a dsp__mesh_src and writes as it goes: memory does not grow with the
 * mesh. OBJ and PLY store v upwards (their convention), glTF downwards like
 * ours. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "core/limits.h"
#include "output/atomic.h"
#include "output/mesh_write.h"

enum { FMT_OBJ = 1, FMT_PLY, FMT_STL, FMT_GLB };

int dsp__mesh_format(const char *path)
{
    const char *dot = strrchr(path, '.');
    if (!dot) return 0;
    if (!strcasecmp(dot, ".obj")) return FMT_OBJ;
    if (!strcasecmp(dot, ".ply")) return FMT_PLY;
    if (!strcasecmp(dot, ".stl")) return FMT_STL;
    if (!strcasecmp(dot, ".glb")) return FMT_GLB;
    return 0;
}

/* Binary output through a 64 KiB buffer: a vertex is a handful of 4-byte
 * fields, and stdio per field would cost more than making the vertex. */
typedef struct outbuf { FILE *f; size_t n; unsigned char b[1 << 16]; } outbuf;

static void flush(outbuf *o)
{
    fwrite(o->b, 1, o->n, o->f);
    o->n = 0;
}

static inline void put_bytes(outbuf *o, const void *p, size_t k)
{
    if (o->n + k > sizeof o->b) flush(o);
    memcpy(o->b + o->n, p, k);
    o->n += k;
}

/* Little-endian 32-bit: the machines we build for are little-endian. */
static inline void put32(outbuf *o, uint32_t v)
{
    unsigned char b[4] = {(unsigned char)v, (unsigned char)(v >> 8), (unsigned char)(v >> 16), (unsigned char)(v >> 24)};
    put_bytes(o, b, 4);
}

static inline void putf(outbuf *o, float v)
{
    uint32_t u;
    memcpy(&u, &v, 4);
    put32(o, u);
}

/* Numbers the distinct values of n items of dim (<= 3) floats, compared
 * bit for bit: id[k] for item k; the distinct values, in id order, go to
 * out (dim floats each). Returns their count, 0 when out of memory. */
typedef struct keyed { uint32_t key[3]; uint32_t k; } keyed;

static int cmp_keyed(const void *a, const void *b)
{
    const keyed *x = a, *y = b;
    int c = memcmp(x->key, y->key, sizeof x->key);
    return c ? c : (x->k > y->k) - (x->k < y->k);
}

static uint32_t distinct(const float *v, int dim, uint32_t n, uint32_t *id, float *out)
{
    keyed *s = dsp__malloc_big(sizeof *s * (n ? n : 1));
    if (!s) return 0;
    for (uint32_t k = 0; k < n; k++) {
        memset(s[k].key, 0, sizeof s[k].key);
        memcpy(s[k].key, v + (size_t)dim * k, sizeof(float) * (size_t)dim);
        s[k].k = k;
    }
    qsort(s, n, sizeof *s, cmp_keyed);
    uint32_t count = 0;
    for (uint32_t i = 0; i < n; i++) {
        if (i == 0 || memcmp(s[i].key, s[i - 1].key, sizeof s[i].key)) {
            memcpy(out + (size_t)dim * count, s[i].key, sizeof(float) * (size_t)dim);
            count++;
        }
        id[s[i].k] = count - 1;
    }
    free(s);
    return count;
}

static int has_origin(const dsp__mesh_src *s) { return s->origin[0] != 0 || s->origin[1] != 0 || s->origin[2] != 0; }

/* A position line: float as it is, or in double from the origin (15
 * significant digits: a micrometre at a UTM northing). */
static void obj_position(FILE *f, const dsp__mesh_src *s, const float p[3])
{
    if (!has_origin(s)) fprintf(f, "v %.9g %.9g %.9g\n", p[0], p[1], p[2]);
    else fprintf(f, "v %.15g %.15g %.15g\n", s->origin[0] + p[0], s->origin[1] + p[1], s->origin[2] + p[2]);
}

/* OBJ of a mesh in memory: positions, normals and uv each written once. */
static int write_obj_shared(FILE *f, const dsp__mesh_src *s)
{
    uint32_t n = (uint32_t)s->nverts;
    float *pos = dsp__malloc_big(sizeof(float) * 3 * (n ? n : 1)), *nrm = dsp__malloc_big(sizeof(float) * 3 * (n ? n : 1));
    float *uv = dsp__malloc_big(sizeof(float) * 2 * (n ? n : 1)), *val = dsp__malloc_big(sizeof(float) * 3 * (n ? n : 1));
    uint32_t *ip = dsp__malloc_big(sizeof(uint32_t) * 3 * (n ? n : 1)), *in = ip ? ip + n : NULL, *iu = ip ? ip + 2 * (size_t)n : NULL;
    int ok = pos && nrm && uv && val && ip;
    for (uint32_t k = 0; ok && k < n; k++) {
        s->vertex(s->ctx, k, pos + 3 * (size_t)k, nrm + 3 * (size_t)k, s->has_uv ? uv + 2 * (size_t)k : NULL);
        if (!s->has_uv) uv[2 * (size_t)k] = uv[2 * (size_t)k + 1] = 0.0f;
    }
    fprintf(f, "# displace: %llu vertices, %llu triangles\n", (unsigned long long)s->nverts,
            (unsigned long long)s->ntris);
    uint32_t c;
    if (ok && (c = distinct(pos, 3, n, ip, val)) > 0)
        for (uint32_t i = 0; i < c; i++) obj_position(f, s, val + 3 * i);
    else ok = 0;
    if (ok && (c = distinct(nrm, 3, n, in, val)) > 0)
        for (uint32_t i = 0; i < c; i++) fprintf(f, "vn %.9g %.9g %.9g\n", val[3 * i], val[3 * i + 1], val[3 * i + 2]);
    else ok = 0;
    if (ok && s->has_uv && (c = distinct(uv, 2, n, iu, val)) > 0)
        for (uint32_t i = 0; i < c; i++) fprintf(f, "vt %.9g %.9g\n", val[2 * i], 1.0f - val[2 * i + 1]);
    else if (s->has_uv) ok = 0;
    for (uint64_t t = 0; ok && t < s->ntris; t++) {
        uint32_t i[3];
        s->triangle(s->ctx, t, i);
        if (s->has_uv)
            fprintf(f, "f %u/%u/%u %u/%u/%u %u/%u/%u\n", ip[i[0]] + 1, iu[i[0]] + 1, in[i[0]] + 1, ip[i[1]] + 1,
                    iu[i[1]] + 1, in[i[1]] + 1, ip[i[2]] + 1, iu[i[2]] + 1, in[i[2]] + 1);
        else
            fprintf(f, "f %u//%u %u//%u %u//%u\n", ip[i[0]] + 1, in[i[0]] + 1, ip[i[1]] + 1, in[i[1]] + 1,
                    ip[i[2]] + 1, in[i[2]] + 1);
    }
    free(pos); free(nrm); free(uv); free(val); free(ip);
    return ok;
}

static void write_obj(FILE *f, const dsp__mesh_src *s)
{
    fprintf(f, "# displace: %llu vertices, %llu triangles\n", (unsigned long long)s->nverts,
            (unsigned long long)s->ntris);
    for (uint64_t k = 0; k < s->nverts; k++) {
        float p[3], q[3], uv[2] = {0, 0};
        dsp__mesh_progress(s, k, s->nverts, 0, 2);
        s->vertex(s->ctx, k, p, q, s->has_uv ? uv : NULL);
        obj_position(f, s, p);
        fprintf(f, "vn %.9g %.9g %.9g\n", q[0], q[1], q[2]);
        if (s->has_uv) fprintf(f, "vt %.9g %.9g\n", uv[0], 1.0f - uv[1]);
    }
    for (uint64_t t = 0; t < s->ntris; t++) {
        uint32_t i[3];
        dsp__mesh_progress(s, t, s->ntris, 1, 2);
        s->triangle(s->ctx, t, i);
        if (s->has_uv)
            fprintf(f, "f %u/%u/%u %u/%u/%u %u/%u/%u\n", i[0] + 1, i[0] + 1, i[0] + 1, i[1] + 1, i[1] + 1,
                    i[1] + 1, i[2] + 1, i[2] + 1, i[2] + 1);
        else
            fprintf(f, "f %u//%u %u//%u %u//%u\n", i[0] + 1, i[0] + 1, i[1] + 1, i[1] + 1, i[2] + 1, i[2] + 1);
    }
}

static void write_ply(outbuf *o, const dsp__mesh_src *s)
{
    FILE *f = o->f;
    const int dbl = has_origin(s);   /* positions in double: from the origin, exactly */
    fprintf(f, "ply\nformat binary_little_endian 1.0\ncomment displace\nelement vertex %llu\n"
               "property %s x\nproperty %s y\nproperty %s z\n"
               "property float nx\nproperty float ny\nproperty float nz\n%s"
               "element face %llu\nproperty list uchar uint vertex_indices\nend_header\n",
            (unsigned long long)s->nverts, dbl ? "double" : "float", dbl ? "double" : "float", dbl ? "double" : "float",
            s->has_uv ? "property float s\nproperty float t\n" : "", (unsigned long long)s->ntris);
    for (uint64_t k = 0; k < s->nverts; k++) {
        float p[3], q[3], uv[2];
        dsp__mesh_progress(s, k, s->nverts, 0, 2);
        s->vertex(s->ctx, k, p, q, s->has_uv ? uv : NULL);
        for (int c = 0; c < 3 && dbl; c++) {
            double d = s->origin[c] + p[c];
            put_bytes(o, &d, 8);   /* little-endian, as put32 assumes */
        }
        float rec[8] = {p[0], p[1], p[2], q[0], q[1], q[2], uv[0], 1.0f - uv[1]};
        for (int c = dbl ? 3 : 0; c < (s->has_uv ? 8 : 6); c++) putf(o, rec[c]);
    }
    for (uint64_t t = 0; t < s->ntris; t++) {
        uint32_t i[3];
        dsp__mesh_progress(s, t, s->ntris, 1, 2);
        s->triangle(s->ctx, t, i);
        put_bytes(o, "\3", 1);
        put32(o, i[0]); put32(o, i[1]); put32(o, i[2]);
    }
    flush(o);
}

static void write_stl(outbuf *o, const dsp__mesh_src *s)
{
    char header[80];
    memset(header, 0, sizeof header);
    snprintf(header, sizeof header, "displace binary STL");
    put_bytes(o, header, 80);
    put32(o, (uint32_t)s->ntris);
    for (uint64_t t = 0; t < s->ntris; t++) {
        uint32_t i[3];
        float p[3][3];
        dsp__mesh_progress(s, t, s->ntris, 0, 1);
        s->triangle(s->ctx, t, i);
        for (int k = 0; k < 3; k++) {
            s->vertex(s->ctx, i[k], p[k], NULL, NULL);
            for (int c = 0; c < 3; c++) p[k][c] = (float)(s->origin[c] + p[k][c]);
        }
        float e1[3], e2[3], rec[12];
        for (int c = 0; c < 3; c++) { e1[c] = p[1][c] - p[0][c]; e2[c] = p[2][c] - p[0][c]; }
        float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        float l = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), r = l > 0.0f ? 1.0f / l : 0.0f;
        for (int c = 0; c < 3; c++) rec[c] = n[c] * r;
        memcpy(rec + 3, p, sizeof p);
        put_bytes(o, rec, sizeof rec);     /* little-endian floats, as put32 writes */
        put_bytes(o, "\0\0", 2);
    }
    flush(o);
}

/* One interleaved buffer: position, normal, uv (32 bytes a vertex, 24 without
 * uv), then the indices. */
static int write_glb(outbuf *o, const dsp__mesh_src *s)
{
    float lo[3] = {FLT_MAX, FLT_MAX, FLT_MAX}, hi[3] = {-FLT_MAX, -FLT_MAX, -FLT_MAX};
    for (uint64_t k = 0; k < s->nverts; k++) {
        float p[3];
        dsp__mesh_progress(s, k, s->nverts, 0, 3);
        s->vertex(s->ctx, k, p, NULL, NULL);
        for (int c = 0; c < 3; c++) { lo[c] = fminf(lo[c], p[c]); hi[c] = fmaxf(hi[c], p[c]); }
    }
    uint64_t stride = s->has_uv ? 32 : 24, vbytes = s->nverts * stride, ibytes = s->ntris * 12;
    uint64_t bin = vbytes + ibytes;
    char json[4096], uv_accessor[160] = "", node[160] = "{\"mesh\":0}";
    if (has_origin(s))
        snprintf(node, sizeof node, "{\"mesh\":0,\"translation\":[%.17g,%.17g,%.17g]}", s->origin[0], s->origin[1],
                 s->origin[2]);
    if (s->has_uv)
        snprintf(uv_accessor, sizeof uv_accessor,
                 "{\"bufferView\":0,\"byteOffset\":24,\"componentType\":5126,\"count\":%llu,\"type\":\"VEC2\"},",
                 (unsigned long long)s->nverts);
    int len = snprintf(json, sizeof json,
        "{\"asset\":{\"version\":\"2.0\",\"generator\":\"displace\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],"
        "\"nodes\":[%s],\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1%s},"
        "\"indices\":%d,\"mode\":4}]}],\"buffers\":[{\"byteLength\":%llu}],\"bufferViews\":["
        "{\"buffer\":0,\"byteOffset\":0,\"byteLength\":%llu,\"byteStride\":%llu,\"target\":34962},"
        "{\"buffer\":0,\"byteOffset\":%llu,\"byteLength\":%llu,\"target\":34963}],\"accessors\":["
        "{\"bufferView\":0,\"byteOffset\":0,\"componentType\":5126,\"count\":%llu,\"type\":\"VEC3\","
        "\"min\":[%.9g,%.9g,%.9g],\"max\":[%.9g,%.9g,%.9g]},"
        "{\"bufferView\":0,\"byteOffset\":12,\"componentType\":5126,\"count\":%llu,\"type\":\"VEC3\"},"
        "%s{\"bufferView\":1,\"byteOffset\":0,\"componentType\":5125,\"count\":%llu,\"type\":\"SCALAR\"}]}",
        node, s->has_uv ? ",\"TEXCOORD_0\":2" : "", s->has_uv ? 3 : 2, (unsigned long long)bin,
        (unsigned long long)vbytes, (unsigned long long)stride, (unsigned long long)vbytes,
        (unsigned long long)ibytes, (unsigned long long)s->nverts, lo[0], lo[1], lo[2], hi[0], hi[1], hi[2],
        (unsigned long long)s->nverts, uv_accessor, (unsigned long long)s->ntris * 3);
    if (len <= 0 || len >= (int)sizeof json - 4) return 0;
    while (len % 4) json[len++] = ' ';
    uint64_t total = 12 + 8 + (uint64_t)len + 8 + bin;
    if (total > 0xffffffffu) return 0;
    put_bytes(o, "glTF", 4); put32(o, 2); put32(o, (uint32_t)total);
    put32(o, (uint32_t)len); put_bytes(o, "JSON", 4); put_bytes(o, json, (size_t)len);
    put32(o, (uint32_t)bin); put_bytes(o, "BIN\0", 4);
    for (uint64_t k = 0; k < s->nverts; k++) {
        float p[3], q[3], uv[2];
        dsp__mesh_progress(s, k, s->nverts, 1, 3);
        s->vertex(s->ctx, k, p, q, s->has_uv ? uv : NULL);
        float rec[8] = {p[0], p[1], p[2], q[0], q[1], q[2], uv[0], uv[1]};
        for (int c = 0; c < (s->has_uv ? 8 : 6); c++) putf(o, rec[c]);
    }
    for (uint64_t t = 0; t < s->ntris; t++) {
        uint32_t i[3];
        dsp__mesh_progress(s, t, s->ntris, 2, 3);
        s->triangle(s->ctx, t, i);
        put32(o, i[0]); put32(o, i[1]); put32(o, i[2]);
    }
    flush(o);
    return 1;
}

/* Every number the writers are given passes here: a file never holds an
 * inf or a NaN (huge coordinates, an overflowing strength or midlevel). */
typedef struct finite_src { const dsp__mesh_src *inner; uint64_t bad; } finite_src;

static void finite_vertex(void *ctx, uint64_t k, float pos[3], float nrm[3], float uv[2])
{
    finite_src *f = ctx;
    f->inner->vertex(f->inner->ctx, k, pos, nrm, uv);
    int ok = isfinite(pos[0]) && isfinite(pos[1]) && isfinite(pos[2]);
    if (nrm) ok &= isfinite(nrm[0]) && isfinite(nrm[1]) && isfinite(nrm[2]);
    if (uv) ok &= isfinite(uv[0]) && isfinite(uv[1]);
    if (!ok && !f->bad) f->bad = k + 1;
}

static void finite_triangle(void *ctx, uint64_t t, uint32_t idx[3])
{
    const finite_src *f = ctx;
    f->inner->triangle(f->inner->ctx, t, idx);
}

dsp_result dsp__write_mesh_src(const char *path, const dsp__mesh_src *inner, char *err, size_t n)
{
    finite_src fs = {inner, 0};
    dsp__mesh_src checked = *inner, *src = &checked;
    checked.ctx = &fs;
    checked.vertex = finite_vertex;
    checked.triangle = finite_triangle;
    int fmt = dsp__mesh_format(path);
    if (!fmt) return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "%s: not a mesh name (.obj, .ply, .stl, .glb)", path);
    if (src->nverts > 0xffffffffu || src->ntris > 0xffffffffu)
        return dsp__fail(err, n, DSP_ERR_TOO_LARGE, "%s: too many vertices or triangles", path);
    dsp__atomic a;
    dsp_result r = dsp__atomic_open(&a, path, err, n);
    if (r != DSP_OK) return r;
    /* The binary formats' size is known before a byte is written (OBJ's
     * text is not): a disk too small fails now, not after gigabytes. */
    uint64_t vsize = src->has_uv ? 32 : 24;
    uint64_t need = fmt == FMT_STL ? 84 + 50 * src->ntris
                    : fmt == FMT_PLY ? (vsize + (has_origin(src) ? 12 : 0)) * src->nverts + 13 * src->ntris
                    : fmt == FMT_GLB ? vsize * src->nverts + 12 * src->ntris
                                     : 0;
    if ((r = dsp__atomic_room(&a, need, err, n)) != DSP_OK) {
        dsp__atomic_close(&a, 0, NULL, 0);
        return r;
    }
    outbuf *o = fmt == FMT_OBJ ? NULL : malloc(sizeof *o);
    if (fmt != FMT_OBJ && !o) {
        dsp__atomic_close(&a, 0, NULL, 0);
        return dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", path);
    }
    if (o) { o->f = a.f; o->n = 0; }
    int ok = 1;
    /* sharing holds the mesh's attributes twice over (72 bytes a vertex):
     * beyond the budget, one line per vertex as for grids */
    if (fmt == FMT_OBJ && src->share_obj && dsp__fits_memory(src->nverts * 72)) ok = write_obj_shared(a.f, src);
    else if (fmt == FMT_OBJ) write_obj(a.f, src);
    else if (fmt == FMT_PLY) write_ply(o, src);
    else if (fmt == FMT_STL) write_stl(o, src);
    else ok = write_glb(o, src);
    free(o);
    if (!ok || fs.bad) {
        dsp__atomic_close(&a, 0, NULL, 0);
        if (fmt == FMT_OBJ && !fs.bad) return dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", path);
        if (fs.bad)
            return dsp__fail(err, n, DSP_ERR_INVALID_ARG,
                             "%s: vertex %llu is not finite (inf or NaN: coordinates, strength or midlevel too "
                             "large); nothing written", path, (unsigned long long)(fs.bad - 1));
        return dsp__fail(err, n, DSP_ERR_TOO_LARGE, "%s: above the 4 GiB of a .glb file", path);
    }
    return dsp__atomic_close(&a, 1, err, n);
}

/* ---- an in-memory mesh as a source ---- */

static void mesh_vertex(void *ctx, uint64_t k, float pos[3], float nrm[3], float uv[2])
{
    const dsp_mesh *m = ctx;
    memcpy(pos, m->pos + 3 * k, sizeof(float) * 3);
    if (nrm) memcpy(nrm, m->nrm + 3 * k, sizeof(float) * 3);
    if (uv) memcpy(uv, m->uv + 2 * k, sizeof(float) * 2);
}

static void mesh_triangle(void *ctx, uint64_t t, uint32_t idx[3])
{
    const dsp_mesh *m = ctx;
    memcpy(idx, m->idx + 3 * t, sizeof(uint32_t) * 3);
}

dsp_result dsp_mesh_write(const char *path, const dsp_mesh *m, char *err, size_t n)
{
    dsp__mesh_src src = {m->nverts, m->ntris, m->uv != NULL, (void *)m, mesh_vertex, mesh_triangle, NULL, NULL, 1, {0}};
    return dsp__write_mesh_src(path, &src, err, n);
}
