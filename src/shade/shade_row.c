/* shade_row.c - the pixel stage of SPEC 6 for one row of a tile, written as
 * branch-free loops over structure-of-arrays so the compiler vectorizes them
 * across pixels; built portable, for AVX2 + FMA and for AVX-512 (pipeline.h,
 * kernels). The texture lookups are sample/sample.h's n-point functions,
 * inlined here: texel fetches stay per pixel (an RGBA texel is one 16-byte
 * load, cheaper than four gathers), the blend takes their colours as planes
 * (core/lanes.h), 8 or 16 pixels a step.
 *
 * Per pixel: E = env(R) material, C1 = F material + (1 - F) E,
 * shade = C1 + L.rgb (C1 / 2 - C1), out = L.a shade + (1 - L.a) bg, where bg
 * is the background and L.a = 0 where the rasterizer left no surface.
 * With a colour background only the row's covered span is computed; the
 * rest is the colour's bytes. */
#include <stdint.h>

#include "pipeline.h"
#include "core/lanes.h"
#include "shade/store_row.h"

enum { N = DSP__TILE };

static void background_n(const dsp__frame *f, int px0, int py, int n, dsp__v4 *bg)
{
    if (f->background == DSP_BACKGROUND_ENV) {
        float dx[N] = {0}, dy[N] = {0}, dz[N] = {0};   /* n <= N; zeros keep the analysis quiet */
        const float y = (1.0f - 2.0f * ((float)py + 0.5f) / (float)f->height) * f->tan_half_fov;
        for (int k = 0; k < n; k++) {
            float x = (((float)(px0 + k) + 0.5f) * (2.0f / (float)f->width) - 1.0f) * f->tan_half_fov * f->view_aspect;
            dx[k] = f->cam_right.x * x + f->cam_up.x * y + f->cam_fwd.x;
            dy[k] = f->cam_right.y * x + f->cam_up.y * y + f->cam_fwd.y;
            dz[k] = f->cam_right.z * x + f->cam_up.z * y + f->cam_fwd.z;
        }
        dsp__env_n(&f->env, dx, dy, dz, n, bg);
    } else if (f->background == DSP_BACKGROUND_IMAGE) {
        const dsp_image *img = f->background_image;
        float x[N] = {0}, y[N] = {0};   /* as above */
        const float yy = ((float)py + 0.5f) / (float)f->height * (float)img->height - 0.5f;
        for (int k = 0; k < n; k++) {
            x[k] = ((float)(px0 + k) + 0.5f) / (float)f->width * (float)img->width - 0.5f;
            y[k] = yy;
        }
        dsp__taps(img, 0, 0, img->width, img->height, x, y, n, DSP__CLAMP, DSP__CLAMP, bg);
    }
}

/* RGBA8 of DSP__LANES pixels' planes (SPEC 6 rounding: clamp to [0, 1],
 * NaN to 0, then (int)(255 x + 0.5); alpha 255). */
static inline void planes_to_rgba8(const dsp__vf c[3], uint8_t *dst)
{
    dsp__vi q[3];
    for (int i = 0; i < 3; i++) {
        dsp__vf x = dsp__vf_sel(c[i] > 0.0f, c[i], dsp__vf_set1(0.0f));   /* NaN to 0 */
        x = dsp__vf_sel(x < 1.0f, x, dsp__vf_set1(1.0f));
        q[i] = __builtin_convertvector(x * 255.0f + 0.5f, dsp__vi);
    }
    const dsp__vi px = q[0] | q[1] << 8 | q[2] << 16 | (int32_t)0xff000000u;
    memcpy(dst, &px, sizeof px);
}

/* RGBA8 of the n colours c, readable and writable (dst) to n rounded up to
 * DSP__LANES. */
static void to_rgba8(const dsp__v4 *c, int n, uint8_t *dst)
{
    for (int k = 0; k < n; k += DSP__LANES) {
        dsp__vf planes[4];
        dsp__planes_of(c + k, planes);
        planes_to_rgba8(planes, dst + 4 * k);
    }
}

/* SPEC 6's blend of the steps [c0, c1) of a row around its covered span
 * (vis entries p0..; c0 and c1 multiples of DSP__LANES),
 * from the environment's colours e and the logo's l, over the background bg
 * (NULL: the colour one), DSP__LANES pixels a step with each channel in its
 * own vector: C1 = F M + (1 - F) E M = M (F + (1 - F) E), shade = C1 (1 - L
 * / 2), out = bg + A (shade - bg) where vis has a surface (A > 0 there:
 * the mask kept only alpha above the cutoff, which is >= 0) and bg exactly
 * elsewhere, whatever e and l hold in the steps' lanes outside the span.
 * To RGBA8 in dst, or (dst NULL) as float RGBA into e. */
static void blend_span(const dsp__frame *f, const dsp__vis *vis, int p0, int c0, int c1, const dsp__v4 *bg,
                       dsp__v4 *e, dsp__v4 *l, uint8_t *dst)
{
    const dsp__vf mat[3] = {dsp__vf_set1(f->material.x), dsp__vf_set1(f->material.y), dsp__vf_set1(f->material.z)};
    dsp__vf B[4] = {dsp__vf_set1(f->background_color.x), dsp__vf_set1(f->background_color.y),
                    dsp__vf_set1(f->background_color.z), dsp__vf_set1(1.0f)};
    for (int k = c0; k < c1; k += DSP__LANES) {
        dsp__vf E[4], L[4], px[4];
        dsp__planes_of(e + k, E);
        dsp__planes_of(l + k, L);
        if (bg) dsp__planes_of(bg + k, B);
        /* the lanes with a surface, A = L.a > 0 (elsewhere vis is stale and
         * the background is kept, whatever shade holds there) */
        const dsp__vf A = L[3], F = dsp__vf_load(vis->attr[DSP__A_F] + p0 + k);
        const dsp__vi surface = (dsp__vf_load(vis->z + p0 + k) < 1.0f) & (A > 0.0f);
        for (int c = 0; c < 3; c++) {
            dsp__vf shade = mat[c] * (F + (1.0f - F) * E[c]) * (1.0f - 0.5f * L[c]);
            px[c] = dsp__vf_sel(surface, B[c] + A * (shade - B[c]), B[c]);
        }
        px[3] = dsp__vf_set1(1.0f);
        if (dst) planes_to_rgba8(px, dst + 4 * k);
        else dsp__texels_of(px, e + k);
    }
}

/* The running sums of SPEC 10's mean, k columns a pixel (n a multiple of
 * it), of the n colours c: the first row of a pixel starts its sums (0 + x
 * is x), the others add to them, in dsp__resolve's order. Alpha is not
 * read. */
static void to_sums(const dsp__v4 *c, int n, int k, int first, float *sums)
{
    const dsp__v4 zero = {0, 0, 0, 0};
    for (int x = 0; x < n / k; x++) {
        dsp__v4 s = zero;
        if (!first) memcpy(&s, sums + 4 * x, sizeof s);
        if (k == 2) s = s + c[2 * x] + c[2 * x + 1];   /* 4 samples: unrolled */
        else for (int i = 0; i < k; i++) s += c[x * k + i];
        memcpy(sums + 4 * x, &s, sizeof s);
    }
}

/* n colours as float RGBA (alpha 1), for SPEC 10's mean. */
static void to_float(const dsp__v4 *c, int step, int n, float *dst)
{
    for (int k = 0; k < n; k++) {   /* one 16-byte store a pixel */
        dsp__v4 x = c[k * step];
        x[3] = 1.0f;
        memcpy(dst + 4 * k, &x, sizeof x);
    }
}

void DSP__KERNEL(dsp__shade_row)(const dsp__frame *f, const dsp__vis *vis, int p0, int px0, int py, int n, uint8_t *out,
                                 float *fdst, int sum_k)
{
    dsp__v4 bg[N], e[N], l[N];
    uint32_t dst32[N];   /* the row's RGBA8 pixels */
    uint8_t *dst = (uint8_t *)dst32;
    const float *z = vis ? vis->z + p0 : NULL;
    int k0 = n, k1 = -1;   /* the covered span [k0, k1], by min / max reductions that vectorize */
    if (z)
        for (int k = 0; k < n; k++) {
            int s = z[k] < 1.0f;
            int lo = s ? k : n, hi = s ? k : -1;
            k0 = lo < k0 ? lo : k0;
            k1 = hi > k1 ? hi : k1;
        }
    const int colour = f->background == DSP_BACKGROUND_COLOR;
    if (colour && !fdst) {   /* the colour's 4 bytes, the span overwritten below */
        uint32_t c;
        memcpy(&c, f->background_rgba8, 4);
        for (int k = 0; k < N; k++) dst32[k] = c;   /* all N: a constant count, whole vectors */
    } else {
        background_n(f, px0, py, n, bg);
        memset(bg + n, 0, sizeof *bg * (size_t)(N - n));   /* the last steps below may read them */
        if (!fdst) to_rgba8(bg, n, dst);                  /* the background's bytes, the span overwritten below */
    }
    if (k1 >= 0) {
        /* Texture work only over the covered span (the row's ends at a
         * silhouette are background), widened to whole steps of the
         * blend: the lookups' loops then run no scalar tail (1080p 7.57 ->
         * 7.46 ms for the taps of the few pixels more). They read the
         * visibility buffer in place, the logo's coordinates already in
         * texels (pipeline.h). In holes and the widening its values are
         * stale (the buffer starts zeroed): the lookups' clamps take them
         * as any value, NaN included (sample.h), and the blend keeps the
         * background there. */
        const int c0 = k0 & -DSP__LANES, c1 = (k1 | (DSP__LANES - 1)) + 1;   /* c1 <= N: N is a multiple */
        const float(*a)[DSP__VIS_STRIDE] = vis->attr;
        const dsp_image *logo = f->logo;
        const int m = c1 - c0, q = p0 + c0;
        dsp__env_n(&f->env, a[DSP__A_RX] + q, a[DSP__A_RY] + q, a[DSP__A_RZ] + q, m, e + c0);
        dsp__taps(logo, 0, 0, logo->width, logo->height, a[DSP__A_U] + q, a[DSP__A_V] + q, m, DSP__CLAMP,
                  DSP__CLAMP, l + c0);
        blend_span(f, vis, p0, c0, c1, colour ? NULL : bg, e, l, fdst ? NULL : dst);
    }
    if (fdst && sum_k > 1) {   /* the row's colours in e, the background outside the span */
        const dsp__v4 cbg = {f->background_color.x, f->background_color.y, f->background_color.z, 1};
        for (int k = 0; k < n; k++)
            if (k < k0 || k > k1) e[k] = colour ? cbg : bg[k];
        to_sums(e, n, sum_k, py % sum_k == 0, fdst);
        return;
    }
    if (fdst) {   /* floats: the span, and the background outside it */
        float *o = fdst;
        const dsp__v4 cbg = {f->background_color.x, f->background_color.y, f->background_color.z, 1};
        const int b0 = k1 >= 0 ? k0 : n;
        to_float(colour ? &cbg : bg, !colour, b0, o);
        if (k1 >= 0) {
            to_float(e + k0, 1, k1 - k0 + 1, o + 4 * k0);
            to_float(colour ? &cbg : bg + k1 + 1, !colour, n - k1 - 1, o + 4 * (k1 + 1));
        }
        return;
    }
    dsp__store_row(out, dst, n);
}
