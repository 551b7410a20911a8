/* fragment.h - template of raster.c's fragment stage for one block width,
 * DSP__FRAG_W = 8 (8 x 1 and 4 x 2 blocks: lanes 0-3 at p, 4-7 at p + h)
 * or 16 (8 x 2 blocks: lanes 0-7 at p, 8-15 at p + h): the covered lanes
 * of a block through depth LESS, the mask and into the visibility buffer.
 * Defines fragments<W>() and attribute<W>() over core/simd.h's v<W>f, v<W>i
 * and their helpers v<W>f_max0, v<W>f_load2, v<W>f_store2_masked, so that
 * both widths are one source. Include from raster.c, after frag_ctx. */
#define DSP__FV DSP__CAT(DSP__CAT(v, DSP__FRAG_W), f)
#define DSP__FI DSP__CAT(DSP__CAT(v, DSP__FRAG_W), i)
#define DSP__FN(name) DSP__CAT(DSP__CAT(DSP__FV, _), name)

/* Attribute k of triangle lane l at perspective weights b1, b2 (b0 = 1 -
 * b1 - b2): a0 + b1 (a1 - a0) + b2 (a2 - a0), two FMAs where the three
 * products took three operations; R and F from the setup (pipeline.h's
 * DSP__RV_ATTR first), u and v from the group's (raster.c). */
static inline DSP__FV DSP__CAT(attribute, DSP__FRAG_W)(const frag_ctx *c, const dsp__setup *S, int l, int k,
                                                       DSP__FV b1, DSP__FV b2)
{
    if (k < DSP__RV_ATTR) return S->attr[0][k][l] + b1 * S->attr[1][k][l] + b2 * S->attr[2][k][l];
    k -= DSP__RV_ATTR;
    return c->uv[0][k][l] + b1 * c->uv[1][k][l] + b2 * c->uv[2][k][l];
}

/* -1 in the lanes whose logo alpha at texel coordinates (u, v) (bilinear,
 * clamped) is above the cutoff: one n-point call for the block, which
 * vectorizes across its lanes, where a call a lane was 4% of a 1080p
 * frame. */
static inline DSP__FI DSP__CAT(logo_alpha_above, DSP__FRAG_W)(const dsp_image *logo, float cutoff, DSP__FV u,
                                                              DSP__FV v)
{
    float x[DSP__FRAG_W], y[DSP__FRAG_W];
    dsp__v4 a[DSP__FRAG_W];
    memcpy(x, &u, sizeof x);
    memcpy(y, &v, sizeof y);
    dsp__taps(logo, 0, 0, logo->width, logo->height, x, y, DSP__FRAG_W, DSP__CLAMP, DSP__CLAMP, a);
    DSP__FV alpha;
    for (int i = 0; i < DSP__FRAG_W; i++) alpha[i] = a[i][3];
    return alpha > cutoff;
}

/* The covered lanes `in` of one block: depth LESS, then the mask, then the
 * visibility buffer. */
static inline __attribute__((always_inline)) void DSP__CAT(fragments, DSP__FRAG_W)(const frag_ctx *c,
                                                                                  const dsp__setup *S, int l,
                                                                                  DSP__FI in, int p, int h,
                                                                                  DSP__FV x, DSP__FV y)
{
    dsp__vis *vis = c->vis;
    DSP__FV z = S->zc[l] + S->zdx[l] * x + S->zdy[l] * y;   /* no division before the depth test */
    DSP__FV zold = DSP__FN(load2)(vis->z + p, h);
    DSP__FI pass = in & (z < zold);   /* rarely empty: no branch, which would be hard to predict */
    /* Screen-space weights. A pixel that snapping adds at an edge may have a
     * weight slightly below 0: depth extrapolates by a hair there, the
     * attributes use weights clamped to >= 0. */
    DSP__FV w1 = S->w1c[l] + S->w1dx[l] * x + S->w1dy[l] * y, w2 = S->w2c[l] + S->w2dx[l] * x + S->w2dy[l] * y;
    DSP__FV w0 = DSP__FN(max0)(1.0f - w1 - w2);
    w1 = DSP__FN(max0)(w1);
    w2 = DSP__FN(max0)(w2);
    DSP__FV q0 = w0 * S->iw[0][l], q1 = w1 * S->iw[1][l], q2 = w2 * S->iw[2][l];
    DSP__FV r = 1.0f / (q0 + q1 + q2);
    DSP__FV b1 = q1 * r, b2 = q2 * r;
    if (c->test_mask[l]) {
        const dsp__frame *f = c->f;
        DSP__FV u = DSP__CAT(attribute, DSP__FRAG_W)(c, S, l, DSP__A_U, b1, b2);
        DSP__FV v = DSP__CAT(attribute, DSP__FRAG_W)(c, S, l, DSP__A_V, b1, b2);
        pass &= DSP__CAT(logo_alpha_above, DSP__FRAG_W)(f->logo, f->cutoff, u, v);
    }
    DSP__FN(store2_masked)(vis->z + p, h, pass, z);
    for (int k = 0; k < DSP__NATTR; k++)
        DSP__FN(store2_masked)(vis->attr[k] + p, h, pass, DSP__CAT(attribute, DSP__FRAG_W)(c, S, l, k, b1, b2));
    vis->covered = 1;
}

#undef DSP__FV
#undef DSP__FI
#undef DSP__FN
#undef DSP__FRAG_W
