/* reference.c - see reference.h. Written straight from SPEC.md, favouring
 * clarity over speed: one triangle at a time over a full-frame depth buffer. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "reference.h"

#define PI 3.14159265358979323846

typedef struct { double x, y, z; } dvec;

static dvec dv(double x, double y, double z) { dvec r = {x, y, z}; return r; }
static dvec add(dvec a, dvec b) { return dv(a.x + b.x, a.y + b.y, a.z + b.z); }
static dvec sub(dvec a, dvec b) { return dv(a.x - b.x, a.y - b.y, a.z - b.z); }
static dvec mul(dvec a, double s) { return dv(a.x * s, a.y * s, a.z * s); }
static double dot(dvec a, dvec b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static dvec cross(dvec a, dvec b) { return dv(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x); }
static dvec norm(dvec a) { double l = sqrt(dot(a, a)); return l > 0 ? mul(a, 1 / l) : a; }
static double clamp01(double x) { return x < 0 ? 0 : (x > 1 ? 1 : x); }

/* Row-major 3x3 rotation matrices, applied as r * v. */
typedef struct { double m[3][3]; } rot;
static dvec rot_apply(const rot *r, dvec v)
{
    return dv(r->m[0][0] * v.x + r->m[0][1] * v.y + r->m[0][2] * v.z,
              r->m[1][0] * v.x + r->m[1][1] * v.y + r->m[1][2] * v.z,
              r->m[2][0] * v.x + r->m[2][1] * v.y + r->m[2][2] * v.z);
}
static rot rot_mul(rot a, rot b)
{
    rot r;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) r.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
    return r;
}
static rot rot_x(double deg) { double c = cos(deg * PI / 180), s = sin(deg * PI / 180); rot r = {{{1, 0, 0}, {0, c, -s}, {0, s, c}}}; return r; }
static rot rot_y(double deg) { double c = cos(deg * PI / 180), s = sin(deg * PI / 180); rot r = {{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}}; return r; }
static rot rot_z(double deg) { double c = cos(deg * PI / 180), s = sin(deg * PI / 180); rot r = {{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}}; return r; }

/* ---- textures ---- */

static const float *texel(const dsp_image *im, int x, int y) { return im->rgba + ((size_t)y * im->width + x) * 4; }

static int clampi(int i, int n) { return i < 0 ? 0 : (i >= n ? n - 1 : i); }
static int wrapi(int i, int n) { i %= n; return i < 0 ? i + n : i; }

/* Bilinear over a sub-rectangle (ox, oy, w, h) at texel coords (x, y). */
static void bilinear(const dsp_image *im, int ox, int oy, int w, int h, double x, double y, int wrap_x,
                     double out[4])
{
    double fx = floor(x), fy = floor(y), ax = x - fx, ay = y - fy;
    int x0 = (int)fx, y0 = (int)fy;
    int xs[2] = {wrap_x ? wrapi(x0, w) : clampi(x0, w), wrap_x ? wrapi(x0 + 1, w) : clampi(x0 + 1, w)};
    int ys[2] = {clampi(y0, h), clampi(y0 + 1, h)};
    for (int c = 0; c < 4; c++) {
        double a = texel(im, ox + xs[0], oy + ys[0])[c], b = texel(im, ox + xs[1], oy + ys[0])[c];
        double d = texel(im, ox + xs[0], oy + ys[1])[c], e = texel(im, ox + xs[1], oy + ys[1])[c];
        out[c] = (a * (1 - ax) + b * ax) * (1 - ay) + (d * (1 - ax) + e * ax) * ay;
    }
}

static double luma_at(const dsp_image *im, int x, int y)
{
    const float *p = texel(im, x, y);
    return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
}

/* SPEC 3: corner-aligned bilinear height. */
static double height(const dsp_image *im, double u, double v)
{
    double x = u * (im->width - 1), y = v * (im->height - 1);
    int x0 = (int)floor(x), y0 = (int)floor(y);
    double ax = x - x0, ay = y - y0;
    int x1 = clampi(x0 + 1, im->width), y1 = clampi(y0 + 1, im->height);
    x0 = clampi(x0, im->width); y0 = clampi(y0, im->height);
    return (luma_at(im, x0, y0) * (1 - ax) + luma_at(im, x1, y0) * ax) * (1 - ay) +
           (luma_at(im, x0, y1) * (1 - ax) + luma_at(im, x1, y1) * ax) * ay;
}

/* SPEC 7. */
static dvec env(const dsp_image *im, double yaw, dvec d)
{
    d = rot_apply(&(rot){{{cos(-yaw * PI / 180), 0, sin(-yaw * PI / 180)}, {0, 1, 0},
                          {-sin(-yaw * PI / 180), 0, cos(-yaw * PI / 180)}}}, d);
    double out[4];
    int w = im->width, h = im->height;
    if ((long)w * 6 == h || (long)w * 3 == (long)h * 4) {
        int strip = (long)w * 6 == h, S = strip ? w : w / 4;
        dvec c = dv(d.x, d.y, -d.z);
        double ax = fabs(c.x), ay = fabs(c.y), az = fabs(c.z), sc, tc, ma;
        int face; /* 0..5 = +X -X +Y -Y +Z -Z */
        if (az >= ax && az >= ay) { face = c.z >= 0 ? 4 : 5; ma = az; sc = c.z >= 0 ? c.x : -c.x; tc = -c.y; }
        else if (ay >= ax) { face = c.y >= 0 ? 2 : 3; ma = ay; sc = c.x; tc = c.y >= 0 ? c.z : -c.z; }
        else { face = c.x >= 0 ? 0 : 1; ma = ax; sc = c.x >= 0 ? -c.z : c.z; tc = -c.y; }
        double s = (sc / ma + 1) / 2, t = (tc / ma + 1) / 2;
        static const int cross_cell[6][2] = {{2, 1}, {0, 1}, {1, 0}, {1, 2}, {1, 1}, {3, 1}};
        int ox = strip ? 0 : cross_cell[face][0] * S, oy = strip ? face * S : cross_cell[face][1] * S;
        bilinear(im, ox, oy, S, S, s * S - 0.5, t * S - 0.5, 0, out);
    } else {
        dvec n = norm(d);
        double s = 0.5 + (n.x == 0 && n.z == 0 ? 0 : atan2(n.x, -n.z)) / (2 * PI), t = acos(n.y < -1 ? -1 : (n.y > 1 ? 1 : n.y)) / PI;
        bilinear(im, 0, 0, w, h, s * w - 0.5, t * h - 0.5, 1, out);
    }
    return dv(out[0], out[1], out[2]);
}

/* ---- the pipeline ---- */

enum { A_RX, A_RY, A_RZ, A_F, A_U, A_V, NA };
typedef struct { double clip[4]; double a[NA]; } cvert;

typedef struct {
    int w, h;
    double *depth, *attr;       /* attr: NA per pixel */
    unsigned char *hit;
    const dsp_image *logo;
    double cutoff;
} target;

static void raster(target *t, const cvert *v0, const cvert *v1, const cvert *v2)
{
    const cvert *v[3] = {v0, v1, v2};
    double X[3], Y[3], Z[3], IW[3];
    for (int k = 0; k < 3; k++) {
        double w = v[k]->clip[3];
        IW[k] = 1 / w;
        X[k] = (v[k]->clip[0] / w + 1) / 2 * t->w;
        Y[k] = (1 - v[k]->clip[1] / w) / 2 * t->h;
        Z[k] = (v[k]->clip[2] / w + 1) / 2;
    }
    double area = (X[1] - X[0]) * (Y[2] - Y[0]) - (Y[1] - Y[0]) * (X[2] - X[0]);
    if (area == 0) return;
    int order[3] = {0, 1, 2};
    if (area < 0) { order[1] = 2; order[2] = 1; area = -area; }
    double minx = fmin(X[0], fmin(X[1], X[2])), maxx = fmax(X[0], fmax(X[1], X[2]));
    double miny = fmin(Y[0], fmin(Y[1], Y[2])), maxy = fmax(Y[0], fmax(Y[1], Y[2]));
    int x0 = (int)fmax(0, floor(minx)), x1 = (int)fmin(t->w - 1, ceil(maxx));
    int y0 = (int)fmax(0, floor(miny)), y1 = (int)fmin(t->h - 1, ceil(maxy));
    for (int py = y0; py <= y1; py++)
        for (int px = x0; px <= x1; px++) {
            double cx = px + 0.5, cy = py + 0.5, e[3];
            int inside = 1;
            for (int k = 0; k < 3; k++) {
                int a = order[(k + 1) % 3], b = order[(k + 2) % 3];
                double dx = X[b] - X[a], dy = Y[b] - Y[a];
                e[k] = dx * (cy - Y[a]) - dy * (cx - X[a]);
                int owns = dy < 0 || (dy == 0 && dx > 0);
                if (e[k] < 0 || (e[k] == 0 && !owns)) inside = 0;
            }
            if (!inside) continue;
            double bs[3], bp[3], sum = 0;   /* screen and perspective weights, index order */
            for (int k = 0; k < 3; k++) bs[order[k]] = e[k] / area;
            for (int k = 0; k < 3; k++) { bp[k] = bs[k] * IW[k]; sum += bp[k]; }
            double z = bs[0] * Z[0] + bs[1] * Z[1] + bs[2] * Z[2];
            size_t p = (size_t)py * t->w + px;
            if (!(z < t->depth[p])) continue;
            double a[NA];
            for (int i = 0; i < NA; i++) a[i] = (bp[0] * v0->a[i] + bp[1] * v1->a[i] + bp[2] * v2->a[i]) / sum;
            double l[4];
            bilinear(t->logo, 0, 0, t->logo->width, t->logo->height, a[A_U] * t->logo->width - 0.5,
                     a[A_V] * t->logo->height - 0.5, 0, l);
            if (l[3] <= t->cutoff) continue;
            t->depth[p] = z;
            memcpy(t->attr + p * NA, a, sizeof a);
            t->hit[p] = 1;
        }
}

/* Clips against one plane: keep where dist >= 0. */
static int clip(const cvert *in, int n, cvert *out, int far)
{
    int m = 0;
    for (int i = 0; i < n; i++) {
        const cvert *a = &in[i], *b = &in[(i + 1) % n];
        double da = far ? a->clip[3] - a->clip[2] : a->clip[3] + a->clip[2];
        double db = far ? b->clip[3] - b->clip[2] : b->clip[3] + b->clip[2];
        if (da >= 0) out[m++] = *a;
        if ((da >= 0) != (db >= 0)) {
            double s = da / (da - db);
            for (int k = 0; k < 4; k++) out[m].clip[k] = a->clip[k] + (b->clip[k] - a->clip[k]) * s;
            for (int k = 0; k < NA; k++) out[m].a[k] = a->a[k] + (b->a[k] - a->a[k]) * s;
            m++;
        }
    }
    return m;
}

static unsigned char byte(double c) { return (unsigned char)floor(clamp01(c) * 255 + 0.5); }

int ref_render(const dsp_scene *s, uint8_t *rgba)
{
    const dsp_image *hm = s->height_map, *logo = s->logo, *envi = s->env;
    /* SPEC 10: the k x k larger image, each pixel the mean of its samples
     * before clamping (acc), then rounded. */
    int ss = s->samples == 16 ? 4 : s->samples == 9 ? 3 : s->samples == 4 ? 2 : 1;
    int W = s->width * ss, H = s->height * ss;
    double *acc = calloc((size_t)s->width * s->height * 3, sizeof *acc);
    int NX = s->grid_x ? s->grid_x : hm->width, NY = s->grid_y ? s->grid_y : hm->height;
    /* 0 is the default, or the value where its DSP_ZERO_ bit says so */
    const unsigned zero = s->zero_is_value;
    double strength = s->strength || (zero & DSP_ZERO_STRENGTH) ? s->strength : 0.05, mid = s->midlevel;
    dvec mat = s->material.x || s->material.y || s->material.z || (zero & DSP_ZERO_MATERIAL)
                   ? dv(s->material.x, s->material.y, s->material.z) : dv(1.0, 0.98, 0.53);
    double bias = s->fresnel_bias, scale = s->fresnel_scale || (zero & DSP_ZERO_FRESNEL_SCALE) ? s->fresnel_scale : 1;
    double power = s->fresnel_power ? s->fresnel_power : 2;
    dvec eye = s->eye.x || s->eye.y || s->eye.z || (zero & DSP_ZERO_EYE)
                   ? dv(s->eye.x, s->eye.y, s->eye.z) : dv(1.25 * sin(s->time), 1.25 * cos(s->time / 2), 1.5);
    dvec tgt = dv(s->target.x, s->target.y, s->target.z);
    dvec up = (s->up.x || s->up.y || s->up.z) ? dv(s->up.x, s->up.y, s->up.z) : dv(0, 1, 0);
    double fov = s->fov_deg ? s->fov_deg : 60, zn = s->near_plane ? s->near_plane : 0.1;
    double zf = s->far_plane ? s->far_plane : 16;
    double aspect_q = (double)logo->height / logo->width;

    /* Displaced grid and normals. */
    size_t nv = (size_t)NX * NY;
    dvec *P = malloc(nv * sizeof *P);
    cvert *V = malloc(nv * sizeof *V);
    target t = {W, H, malloc(sizeof(double) * W * H), malloc(sizeof(double) * NA * W * H), calloc((size_t)W * H, 1),
                logo, s->alpha_cutoff};
    if (!P || !V || !t.depth || !t.attr || !t.hit || !acc) return -1;
    for (int j = 0; j < NY; j++)
        for (int i = 0; i < NX; i++) {
            double u = (double)i / (NX - 1), v = (double)j / (NY - 1);
            P[(size_t)j * NX + i] = dv(2 * u - 1, aspect_q - 2 * aspect_q * v, strength * (height(hm, u, v) - mid));
        }
    rot M = rot_mul(rot_mul(rot_z(s->rotate_deg.z), rot_y(s->rotate_deg.y)), rot_x(s->rotate_deg.x));
    /* Camera: look-at basis and OpenGL's perspective. */
    dvec f = norm(sub(tgt, eye)), sd = norm(cross(f, up)), u = cross(sd, f);
    double ft = 1 / tan(fov * PI / 360), asp = (double)W / H;
    for (int j = 0; j < NY; j++)
        for (int i = 0; i < NX; i++) {
            dvec T = sub(P[(size_t)j * NX + clampi(i + 1, NX)], P[(size_t)j * NX + clampi(i - 1, NX)]);
            dvec B = sub(P[(size_t)clampi(j - 1, NY) * NX + i], P[(size_t)clampi(j + 1, NY) * NX + i]);
            dvec N = norm(rot_apply(&M, norm(cross(T, B))));
            dvec Pw = rot_apply(&M, P[(size_t)j * NX + i]);
            dvec Vv = norm(sub(eye, Pw));
            double c = dot(N, Vv);
            dvec R = sub(mul(N, 2 * c), Vv);
            double F = bias + scale * pow(clamp01(1 - c), power);
            cvert *o = &V[(size_t)j * NX + i];
            dvec e = sub(Pw, eye);
            double xe = dot(e, sd), ye = dot(e, u), ze = -dot(e, f);
            o->clip[0] = ft / asp * xe;
            o->clip[1] = ft * ye;
            o->clip[2] = (zf + zn) / (zn - zf) * ze + 2 * zf * zn / (zn - zf);
            o->clip[3] = -ze;
            o->a[A_RX] = R.x; o->a[A_RY] = R.y; o->a[A_RZ] = R.z; o->a[A_F] = clamp01(F);
            o->a[A_U] = (double)i / (NX - 1); o->a[A_V] = (double)j / (NY - 1);
        }
    for (int p = 0; p < W * H; p++) t.depth[p] = 1.0;
    for (int j = 0; j + 1 < NY; j++)
        for (int i = 0; i + 1 < NX; i++) {
            size_t a = (size_t)j * NX + i, b = a + NX;
            size_t tris[2][3] = {{a, b, a + 1}, {a + 1, b, b + 1}};
            for (int k = 0; k < 2; k++) {
                cvert p0[9], p1[9];
                p0[0] = V[tris[k][0]]; p0[1] = V[tris[k][1]]; p0[2] = V[tris[k][2]];
                int n = clip(p0, 3, p1, 0);
                n = clip(p1, n, p0, 1);
                for (int q = 1; q + 1 < n; q++) raster(&t, &p0[0], &p0[q], &p0[q + 1]);
            }
        }
    /* Pixel stage and background. */
    double th = tan(fov * PI / 360);
    for (int py = 0; py < H; py++)
        for (int px = 0; px < W; px++) {
            size_t p = (size_t)py * W + px;
            dvec bg;
            if (s->background == DSP_BACKGROUND_ENV) {
                double x = (2 * (px + 0.5) / W - 1) * th * asp, y = (1 - 2 * (py + 0.5) / H) * th;
                bg = env(envi, s->env_yaw, add(add(mul(sd, x), mul(u, y)), f));
            } else if (s->background == DSP_BACKGROUND_IMAGE) {
                const dsp_image *bi = s->background_image;
                double o[4];
                bilinear(bi, 0, 0, bi->width, bi->height, (px + 0.5) / W * bi->width - 0.5,
                         (py + 0.5) / H * bi->height - 0.5, 0, o);
                bg = dv(o[0], o[1], o[2]);
            } else if (s->background == DSP_BACKGROUND_COLOR) {
                bg = dv(s->background_color.x, s->background_color.y, s->background_color.z);
            } else {
                bg = dv(0.06, 0.06, 0.08);
            }
            dvec col = bg;
            if (t.hit[p]) {
                const double *a = t.attr + p * NA;
                dvec E = env(envi, s->env_yaw, dv(a[A_RX], a[A_RY], a[A_RZ]));
                E = dv(E.x * mat.x, E.y * mat.y, E.z * mat.z);
                dvec C1 = add(mul(mat, a[A_F]), mul(E, 1 - a[A_F]));
                dvec C2 = mul(C1, 0.5);
                double l[4];
                bilinear(logo, 0, 0, logo->width, logo->height, a[A_U] * logo->width - 0.5,
                         a[A_V] * logo->height - 0.5, 0, l);
                dvec sh = dv(C1.x + l[0] * (C2.x - C1.x), C1.y + l[1] * (C2.y - C1.y), C1.z + l[2] * (C2.z - C1.z));
                col = add(mul(sh, l[3]), mul(bg, 1 - l[3]));
            }
            double *o = acc + ((size_t)(py / ss) * s->width + (size_t)(px / ss)) * 3;
            o[0] += col.x / (ss * ss);
            o[1] += col.y / (ss * ss);
            o[2] += col.z / (ss * ss);
        }
    for (size_t p = 0; p < (size_t)s->width * s->height; p++) {
        for (int c = 0; c < 3; c++) rgba[p * 4 + c] = byte(acc[p * 3 + c]);
        rgba[p * 4 + 3] = 255;
    }
    free(P); free(V); free(t.depth); free(t.attr); free(t.hit); free(acc);
    return 0;
}

void ref_compare(const uint8_t *a, const uint8_t *b, int w, int h, double *psnr, double *within2)
{
    double se = 0;
    long ok = 0;
    for (long p = 0; p < (long)w * h; p++) {
        int good = 1;
        for (int c = 0; c < 3; c++) {
            int d = a[p * 4 + c] - b[p * 4 + c];
            se += (double)d * d;
            if (d > 2 || d < -2) good = 0;
        }
        ok += good;
    }
    double mse = se / ((double)w * h * 3);
    *psnr = mse > 0 ? 10 * log10(255.0 * 255.0 / mse) : INFINITY;
    *within2 = (double)ok / ((double)w * h);
}
