/* subdiv.c - SPEC 9: uniform subdivision (each triangle into four at its
 * edge midpoints, position, normal and uv interpolated linearly; an edge
 * shared by two triangles gets one midpoint), displacement along the
 * normalised normal by the wrapped bilinear height, area-weighted normals.
 * Also the position groups that keep seams closed. */
#include <stdlib.h>
#include <string.h>

#include "core/heights.h"
#include "core/limits.h"
#include "mesh/mesh.h"
#include "sample/sample.h"

/* ---- hashing ----------------------------------------------------------------- */

static uint64_t mix64(uint64_t x)
{
    x ^= x >> 33; x *= 0xff51afd7ed558ccdull;
    x ^= x >> 33; x *= 0xc4ceb9fe1a85ec53ull;
    return x ^ (x >> 33);
}

static size_t table_size(size_t n)
{
    size_t cap = 16;
    while (cap < 2 * n) cap *= 2;
    return cap;
}

uint32_t *dsp__position_groups(const dsp_mesh *m)
{
    size_t cap = table_size(m->nverts);
    uint32_t *slot = malloc(cap * sizeof *slot), *group = malloc(sizeof *group * (m->nverts ? m->nverts : 1));
    if (!slot || !group) { free(slot); free(group); return NULL; }
    memset(slot, 0xff, cap * sizeof *slot);
    for (uint32_t v = 0; v < m->nverts; v++) {
        uint32_t b[3];
        memcpy(b, m->pos + 3 * (size_t)v, sizeof b);
        for (int k = 0; k < 3; k++) if (b[k] == 0x80000000u) b[k] = 0;   /* -0 == 0 */
        size_t h = mix64((uint64_t)b[0] << 32 ^ (uint64_t)b[1] << 16 ^ b[2]) & (cap - 1);
        for (;; h = (h + 1) & (cap - 1)) {
            if (slot[h] == 0xffffffffu) { slot[h] = v; group[v] = v; break; }
            const float *q = m->pos + 3 * (size_t)slot[h], *p = m->pos + 3 * (size_t)v;
            if (q[0] == p[0] && q[1] == p[1] && q[2] == p[2]) { group[v] = slot[h]; break; }
        }
    }
    free(slot);
    return group;
}

int dsp__mesh_weld(dsp_mesh *m)
{
    enum { K = 8 };   /* floats compared: position, normal, uv */
    size_t cap = table_size(m->nverts);
    uint32_t *slot = malloc(cap * sizeof *slot), *remap = malloc(sizeof *remap * (m->nverts ? m->nverts : 1));
    if (!slot || !remap) { free(slot); free(remap); return 0; }
    memset(slot, 0xff, cap * sizeof *slot);
    uint32_t kept = 0;
    for (uint32_t v = 0; v < m->nverts; v++) {
        float key[K] = {0};
        memcpy(key, m->pos + 3 * (size_t)v, 12);
        memcpy(key + 3, m->nrm + 3 * (size_t)v, 12);
        if (m->uv) memcpy(key + 6, m->uv + 2 * (size_t)v, 8);
        uint64_t h = 0;
        for (int k = 0; k < K; k++) {
            uint32_t b;
            memcpy(&b, key + k, 4);
            h = mix64(h ^ b);
        }
        size_t at = h & (cap - 1);
        for (;; at = (at + 1) & (cap - 1)) {
            if (slot[at] == 0xffffffffu) {   /* new: move it down to its kept place */
                memmove(m->pos + 3 * (size_t)kept, key, 12);
                memmove(m->nrm + 3 * (size_t)kept, key + 3, 12);
                if (m->uv) memmove(m->uv + 2 * (size_t)kept, key + 6, 8);
                slot[at] = kept;
                remap[v] = kept++;
                break;
            }
            uint32_t o = slot[at];
            float other[K] = {0};
            memcpy(other, m->pos + 3 * (size_t)o, 12);
            memcpy(other + 3, m->nrm + 3 * (size_t)o, 12);
            if (m->uv) memcpy(other + 6, m->uv + 2 * (size_t)o, 8);
            if (!memcmp(key, other, sizeof key)) { remap[v] = o; break; }
        }
    }
    for (size_t i = 0; i < 3 * (size_t)m->ntris; i++) m->idx[i] = remap[m->idx[i]];
    m->nverts = kept;
    free(slot);
    free(remap);
    return 1;
}

int dsp__mesh_normals(dsp_mesh *m)
{
    uint32_t *group = dsp__position_groups(m);
    double *sum = calloc((size_t)m->nverts * 3 + 1, sizeof *sum);
    if (!group || !sum) { free(group); free(sum); return 0; }
    for (uint32_t t = 0; t < m->ntris; t++) {
        const uint32_t *i = m->idx + 3 * (size_t)t;
        const float *a = m->pos + 3 * (size_t)i[0], *b = m->pos + 3 * (size_t)i[1], *c = m->pos + 3 * (size_t)i[2];
        double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        for (int k = 0; k < 3; k++)   /* |n| = 2 area: area-weighted */
            for (int c2 = 0; c2 < 3; c2++) sum[3 * (size_t)group[i[k]] + c2] += n[c2];
    }
    for (uint32_t v = 0; v < m->nverts; v++) {
        const double *s = sum + 3 * (size_t)group[v];
        double l = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
        float *o = m->nrm + 3 * (size_t)v;
        for (int c = 0; c < 3; c++) o[c] = l > 0 ? (float)(s[c] / l) : (c == 2 ? 1.0f : 0.0f);
    }
    free(group);
    free(sum);
    return 1;
}

/* ---- subdivision -------------------------------------------------------------- */

typedef struct edge_map { size_t cap; uint64_t *key; uint32_t *val; } edge_map;

/* The midpoint vertex of edge (a, b): found, or made as number `next`. */
static uint32_t midpoint(edge_map *e, uint32_t a, uint32_t b, uint32_t next, int *made)
{
    uint64_t k = a < b ? (uint64_t)a << 32 | b : (uint64_t)b << 32 | a;
    size_t h = mix64(k) & (e->cap - 1);
    for (; e->key[h] != UINT64_MAX; h = (h + 1) & (e->cap - 1))
        if (e->key[h] == k) { *made = 0; return e->val[h]; }
    e->key[h] = k;
    e->val[h] = next;
    *made = 1;
    return next;
}

/* One level: in -> out (out allocated here). */
static int subdivide_once(const dsp_mesh *in, dsp_mesh *out)
{
    uint64_t max_edges = 3ull * in->ntris;
    if (!dsp__mesh_alloc(out, in->nverts + max_edges, 4ull * in->ntris, in->uv != NULL)) return 0;
    edge_map e = {table_size((size_t)max_edges), NULL, NULL};
    e.key = malloc(e.cap * sizeof *e.key);
    e.val = malloc(e.cap * sizeof *e.val);
    if (!e.key || !e.val) { free(e.key); free(e.val); dsp_mesh_free(out); return 0; }
    memset(e.key, 0xff, e.cap * sizeof *e.key);
    memcpy(out->pos, in->pos, sizeof(float) * 3 * in->nverts);
    memcpy(out->nrm, in->nrm, sizeof(float) * 3 * in->nverts);
    if (in->uv) memcpy(out->uv, in->uv, sizeof(float) * 2 * in->nverts);
    uint32_t nv = in->nverts;
    for (uint32_t t = 0; t < in->ntris; t++) {
        const uint32_t *c = in->idx + 3 * (size_t)t;
        uint32_t m[3];
        for (int k = 0; k < 3; k++) {
            uint32_t a = c[k], b = c[(k + 1) % 3];
            int made;
            m[k] = midpoint(&e, a, b, nv, &made);
            if (!made) continue;
            for (int d = 0; d < 3; d++) {   /* symmetric in a, b: the same point from both sides */
                out->pos[3 * (size_t)nv + d] = 0.5f * (in->pos[3 * (size_t)a + d] + in->pos[3 * (size_t)b + d]);
                out->nrm[3 * (size_t)nv + d] = 0.5f * (in->nrm[3 * (size_t)a + d] + in->nrm[3 * (size_t)b + d]);
            }
            if (in->uv)
                for (int d = 0; d < 2; d++)
                    out->uv[2 * (size_t)nv + d] = 0.5f * (in->uv[2 * (size_t)a + d] + in->uv[2 * (size_t)b + d]);
            nv++;
        }
        /* corners keep the winding; (m0 m1 m2) is the middle triangle */
        uint32_t *o = out->idx + 12 * (size_t)t;
        o[0] = c[0]; o[1] = m[0]; o[2] = m[2];
        o[3] = m[0]; o[4] = c[1]; o[5] = m[1];
        o[6] = m[2]; o[7] = m[1]; o[8] = c[2];
        o[9] = m[0]; o[10] = m[1]; o[11] = m[2];
    }
    out->nverts = nv;
    free(e.key);
    free(e.val);
    return 1;
}

static int copy_mesh(const dsp_mesh *in, dsp_mesh *out)
{
    if (!dsp__mesh_alloc(out, in->nverts, in->ntris, in->uv != NULL)) return 0;
    memcpy(out->pos, in->pos, sizeof(float) * 3 * in->nverts);
    memcpy(out->nrm, in->nrm, sizeof(float) * 3 * in->nverts);
    if (in->uv) memcpy(out->uv, in->uv, sizeof(float) * 2 * in->nverts);
    memcpy(out->idx, in->idx, sizeof(uint32_t) * 3 * in->ntris);
    return 1;
}

/* A one-channel height map (dsp_image_to_height) bilinearly at texel
 * coordinates (x, y), repeating: dsp__sample's taps on the one value. */
static double luma_repeat(const dsp_image *img, float x, float y)
{
    int xa, xb, ya, yb;
    float fx, fy;
    dsp__pairs(&x, 1, img->width, 1, DSP__REPEAT, &xa, &xb, &fx);
    dsp__pairs(&y, 1, img->height, img->width, DSP__REPEAT, &ya, &yb, &fy);
    const float a = dsp__height_value(img, (size_t)(ya + xa)), b = dsp__height_value(img, (size_t)(ya + xb));
    const float c = dsp__height_value(img, (size_t)(yb + xa)), d = dsp__height_value(img, (size_t)(yb + xb));
    float top = a + (b - a) * fx, bot = c + (d - c) * fx;
    return top + (bot - top) * fy;
}

dsp_result dsp_mesh_displace(const dsp_mesh *in, int levels, const dsp_image *height, float strength,
                             float midlevel, dsp_mesh *out, char *err, size_t n)
{
    memset(out, 0, sizeof *out);
    if (!in || !height || (!height->rgba && !height->samples16) || levels < 0 || levels > DSP_MAX_SUBDIV || !isfinite(strength) ||
        !isfinite(midlevel))
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "subdiv: levels must be 0 .. %d", DSP_MAX_SUBDIV);
    if (!in->uv) return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "mesh: no texture coordinates (uv) to displace by");
    if ((uint64_t)in->ntris << (2 * levels) > DSP_MAX_MESH_TRIANGLES)
        return dsp__fail(err, n, DSP_ERR_TOO_LARGE, "subdiv: %u triangles x 4^%d is above the limit of %u",
                         in->ntris, levels, DSP_MAX_MESH_TRIANGLES);
    /* The last level holds the mesh before and after (vertices bounded by
     * the old vertices plus three midpoints a triangle), plus its tables. */
    uint64_t tris = (uint64_t)in->ntris << (2 * levels), verts = in->nverts + 3 * (tris / 4);
    if (!dsp__fits_memory(tris * 12 * 2 + verts * 32 * 2 + tris / 4 * 3 * 24))
        return dsp__fail(err, n, DSP_ERR_TOO_LARGE, "subdiv: %d levels of %u triangles exceed the memory limit "
                         "(--max-memory)", levels, in->ntris);
    for (uint32_t i = 0; i < 3 * in->ntris; i++)
        if (in->idx[i] >= in->nverts) return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "mesh: index out of range");
    dsp_mesh cur;
    if (!copy_mesh(in, &cur)) return dsp__fail(err, n, DSP_ERR_NOMEM, "mesh: out of memory");
    for (int l = 0; l < levels; l++) {
        dsp_mesh next;
        int ok = subdivide_once(&cur, &next);
        dsp_mesh_free(&cur);
        if (!ok) return dsp__fail(err, n, DSP_ERR_NOMEM, "subdiv: out of memory");
        cur = next;
    }
    /* Displacement, one offset per position group (the mean height along the
     * normalised sum of the members' normals): for a vertex alone at its
     * position this is exactly SPEC 9. */
    uint32_t *group = dsp__position_groups(&cur);
    double *acc = calloc((size_t)cur.nverts * 5 + 1, sizeof *acc);   /* nx ny nz h count */
    if (!group || !acc) {
        free(group); free(acc); dsp_mesh_free(&cur);
        return dsp__fail(err, n, DSP_ERR_NOMEM, "mesh: out of memory");
    }
    for (uint32_t v = 0; v < cur.nverts; v++) {
        const float *q = cur.nrm + 3 * (size_t)v;
        double l = sqrt((double)q[0] * q[0] + (double)q[1] * q[1] + (double)q[2] * q[2]);
        float x = cur.uv[2 * (size_t)v] * (float)height->width - 0.5f;
        float y = cur.uv[2 * (size_t)v + 1] * (float)height->height - 0.5f;
        double *a = acc + 5 * (size_t)group[v];
        for (int k = 0; k < 3; k++) a[k] += l > 0 ? q[k] / l : 0;
        if (height->channels == 1) {
            a[3] += luma_repeat(height, x, y);
        } else {
            dsp__v4 c = dsp__sample(height, x, y, DSP__REPEAT, DSP__REPEAT);
            a[3] += 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        }
        a[4] += 1;
    }
    for (uint32_t v = 0; v < cur.nverts; v++) {
        const double *a = acc + 5 * (size_t)group[v];
        double l = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        double d = (double)strength * (a[3] / a[4] - (double)midlevel);
        for (int k = 0; k < 3; k++) cur.pos[3 * (size_t)v + k] += (float)(l > 0 ? a[k] / l * d : 0);
    }
    free(group);
    free(acc);
    if (!dsp__mesh_normals(&cur)) {
        dsp_mesh_free(&cur);
        return dsp__fail(err, n, DSP_ERR_NOMEM, "mesh: out of memory");
    }
    *out = cur;
    return DSP_OK;
}
