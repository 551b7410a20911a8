/* test_spec9.c - SPEC 9 checked against a direct implementation written
 * here from the SPEC text, in double, sharing no code with src/: midpoint
 * subdivision (one midpoint an edge), P = P0 + normalize(n) S (h(u, v) - M)
 * with h the luma bilinear at (u W - 0.5, v H - 0.5) wrapping both ways,
 * normals the normalised area-weighted sums of the faces. The library's
 * dsp_mesh_displace must give the same surface: the same vertices (matched
 * by uv, unique on this mesh), positions and normals, the same triangles
 * with the same winding. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "displace.h"

typedef struct ref_mesh { int nv, nt; double *p, *n, *uv; int *t; } ref_mesh;

static int edge_mid(int *keys, int *vals, int cap, int a, int b, int *nv, ref_mesh *m)
{
    int lo = a < b ? a : b, hi = a < b ? b : a;
    for (int k = 0; k < cap; k++)   /* linear probing over (lo, hi) */
        if (keys[2 * k] == lo && keys[2 * k + 1] == hi) return vals[k];
        else if (keys[2 * k] < 0) {
            keys[2 * k] = lo;
            keys[2 * k + 1] = hi;
            int v = vals[k] = (*nv)++;
            for (int d = 0; d < 3; d++) {
                m->p[3 * v + d] = 0.5 * (m->p[3 * a + d] + m->p[3 * b + d]);
                m->n[3 * v + d] = 0.5 * (m->n[3 * a + d] + m->n[3 * b + d]);
            }
            for (int d = 0; d < 2; d++) m->uv[2 * v + d] = 0.5 * (m->uv[2 * a + d] + m->uv[2 * b + d]);
            return v;
        }
    return -1;
}

static double luma(const dsp_image *im, int x, int y)
{
    x = ((x % im->width) + im->width) % im->width;
    y = ((y % im->height) + im->height) % im->height;
    const float *p = im->rgba + ((size_t)y * im->width + x) * 4;
    return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
}

static double h_at(const dsp_image *im, double u, double v)
{
    double x = u * im->width - 0.5, y = v * im->height - 0.5;
    int x0 = (int)floor(x), y0 = (int)floor(y);
    double fx = x - x0, fy = y - y0;
    double top = luma(im, x0, y0) * (1 - fx) + luma(im, x0 + 1, y0) * fx;
    double bot = luma(im, x0, y0 + 1) * (1 - fx) + luma(im, x0 + 1, y0 + 1) * fx;
    return top * (1 - fy) + bot * fy;
}

/* SPEC 9 on mesh `in`, `levels` times, into m (arrays sized for them). */
static void spec9(const dsp_mesh *in, int levels, const dsp_image *im, double S, double M, ref_mesh *m)
{
    int maxt = (int)in->ntris << (2 * levels), maxv = (int)in->nverts + 3 * maxt;
    m->p = calloc((size_t)maxv * 3, sizeof(double));
    m->n = calloc((size_t)maxv * 3, sizeof(double));
    m->uv = calloc((size_t)maxv * 2, sizeof(double));
    m->t = calloc((size_t)maxt * 3, sizeof(int));
    int *t2 = calloc((size_t)maxt * 3, sizeof(int)), *keys = malloc(sizeof(int) * 2 * 3 * maxt),
        *vals = malloc(sizeof(int) * 3 * maxt);
    m->nv = (int)in->nverts;
    m->nt = (int)in->ntris;
    for (int i = 0; i < m->nv * 3; i++) { m->p[i] = in->pos[i]; m->n[i] = in->nrm[i]; }
    for (int i = 0; i < m->nv * 2; i++) m->uv[i] = in->uv[i];
    for (int i = 0; i < m->nt * 3; i++) m->t[i] = (int)in->idx[i];
    for (int l = 0; l < levels; l++) {
        int cap = 3 * m->nt, nt = 0;
        for (int k = 0; k < 2 * cap; k++) keys[k] = -1;
        for (int t = 0; t < m->nt; t++) {
            int a = m->t[3 * t], b = m->t[3 * t + 1], c = m->t[3 * t + 2];
            int ab = edge_mid(keys, vals, cap, a, b, &m->nv, m), bc = edge_mid(keys, vals, cap, b, c, &m->nv, m);
            int ca = edge_mid(keys, vals, cap, c, a, &m->nv, m);
            int q[4][3] = {{a, ab, ca}, {ab, b, bc}, {ca, bc, c}, {ab, bc, ca}};
            memcpy(t2 + 3 * nt, q, sizeof q);
            nt += 4;
        }
        memcpy(m->t, t2, sizeof(int) * 3 * (size_t)nt);
        m->nt = nt;
    }
    for (int v = 0; v < m->nv; v++) {
        double *n = m->n + 3 * v, len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        double d = S * (h_at(im, m->uv[2 * v], m->uv[2 * v + 1]) - M);
        for (int k = 0; k < 3; k++) m->p[3 * v + k] += n[k] / len * d;
    }
    memset(m->n, 0, sizeof(double) * 3 * (size_t)m->nv);
    for (int t = 0; t < m->nt; t++) {   /* cross products: twice the area along the face normal */
        const double *a = m->p + 3 * m->t[3 * t], *b = m->p + 3 * m->t[3 * t + 1], *c = m->p + 3 * m->t[3 * t + 2];
        double e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, f[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double x[3] = {e[1] * f[2] - e[2] * f[1], e[2] * f[0] - e[0] * f[2], e[0] * f[1] - e[1] * f[0]};
        for (int k = 0; k < 3; k++)
            for (int d = 0; d < 3; d++) m->n[3 * m->t[3 * t + k] + d] += x[d];
    }
    for (int v = 0; v < m->nv; v++) {
        double *n = m->n + 3 * v, len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int k = 0; k < 3; k++) n[k] /= len;
    }
    free(t2); free(keys); free(vals);
}

static void ref_free(ref_mesh *m) { free(m->p); free(m->n); free(m->uv); free(m->t); }

/* A height map of 7 x 5 coloured texels (luma, not one channel, is h). */
static dsp_image map(void)
{
    dsp_image im = {.width = 7, .height = 5};
    im.rgba = malloc(sizeof(float) * 4 * 7 * 5);
    for (int i = 0; i < 35; i++) {
        im.rgba[4 * i] = (float)((i * 37) % 11) / 10.0f;
        im.rgba[4 * i + 1] = (float)((i * 13) % 7) / 6.0f;
        im.rgba[4 * i + 2] = (float)((i * 5) % 3) / 2.0f;
        im.rgba[4 * i + 3] = 1;
    }
    return im;
}

static void compare(const char *name, const dsp_mesh *in, int levels, const dsp_image *im, float S, float M)
{
    ref_mesh r;
    spec9(in, levels, im, S, M, &r);
    dsp_mesh d;
    char err[256] = "";
    CHECK(dsp_mesh_displace(in, levels, im, S, M, &d, err, sizeof err) == DSP_OK, "%s: %s", name, err);
    CHECK(d.nverts == (uint32_t)r.nv && d.ntris == (uint32_t)r.nt, "%s: %u/%u vertices/triangles, SPEC 9: %d/%d", name,
          d.nverts, d.ntris, r.nv, r.nt);
    if (d.nverts != (uint32_t)r.nv || d.ntris != (uint32_t)r.nt) { ref_free(&r); dsp_mesh_free(&d); return; }
    int *to = malloc(sizeof(int) * r.nv);   /* library vertex -> reference vertex, by uv */
    long unmatched = 0, moved = 0, turned = 0;
    double worst_p = 0, worst_n = 0;
    for (int v = 0; v < r.nv; v++) {
        int best = -1;
        double bd = 1e30;
        for (int w = 0; w < r.nv; w++) {
            double du = d.uv[2 * v] - r.uv[2 * w], dv = d.uv[2 * v + 1] - r.uv[2 * w + 1], e = du * du + dv * dv;
            if (e < bd) { bd = e; best = w; }
        }
        to[v] = best;
        unmatched += bd > 1e-12;
        double ep = 0, en = 0;
        for (int k = 0; k < 3; k++) {
            ep = fmax(ep, fabs(d.pos[3 * v + k] - r.p[3 * best + k]));
            en = fmax(en, fabs(d.nrm[3 * v + k] - r.n[3 * best + k]));
        }
        moved += ep > 2e-6;
        turned += en > 1e-4;
        worst_p = fmax(worst_p, ep);
        worst_n = fmax(worst_n, en);
    }
    CHECK(unmatched == 0, "%s: %ld vertices with no reference vertex at their uv", name, unmatched);
    CHECK(moved == 0, "%s: %ld positions off SPEC 9 (worst %.3g)", name, moved, worst_p);
    CHECK(turned == 0, "%s: %ld normals off SPEC 9 (worst %.3g)", name, turned, worst_n);
    /* triangles: each of the library's, mapped, is one of the reference's
     * with the same winding (any rotation) */
    long missing = 0;
    char *used = calloc((size_t)r.nt, 1);
    for (uint32_t t = 0; t < d.ntris; t++) {
        int a = to[d.idx[3 * t]], b = to[d.idx[3 * t + 1]], c = to[d.idx[3 * t + 2]], found = 0;
        for (int s = 0; s < r.nt && !found; s++) {
            const int *q = r.t + 3 * s;
            for (int rot = 0; rot < 3 && !found; rot++)
                found = !used[s] && q[rot] == a && q[(rot + 1) % 3] == b && q[(rot + 2) % 3] == c;
            if (found) used[s] = 1;
        }
        missing += !found;
    }
    CHECK(missing == 0, "%s: %ld triangles not in SPEC 9's (or wound the other way)", name, missing);
    printf("%-28s %u vertices, %u triangles: positions within %.2g, normals within %.2g\n", name, d.nverts, d.ntris,
           worst_p, worst_n);
    free(used);
    free(to);
    ref_free(&r);
    dsp_mesh_free(&d);
}

int main(void)
{
    /* An octahedron, normals along the positions, uv spread over more than
     * one tile so that the height wraps both ways. */
    float pos[18] = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1};
    float uv[12] = {0.1f, 0.2f, 1.7f, 0.4f, 0.5f, -0.6f, 0.9f, 1.3f, 0.3f, 0.8f, -0.4f, 0.55f};
    uint32_t idx[24] = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
    dsp_mesh oct = {.nverts = 6, .ntris = 8, .pos = pos, .nrm = pos, .uv = uv, .idx = idx};
    dsp_image im = map();
    compare("octahedron, level 0", &oct, 0, &im, 0.3f, 0.2f);
    compare("octahedron, level 1", &oct, 1, &im, 0.3f, 0.2f);
    compare("octahedron, level 3", &oct, 3, &im, -0.7f, 0.5f);
    compare("octahedron, level 4", &oct, 4, &im, 0.05f, 0.0f);
    dsp_image_free(&im);
    return check_report("test_spec9");
}
