/* tin.c - the triangulator of terrain.h in one piece: greedy insertion into
 * a Delaunay triangulation, then decimation. A hot loop, compiled twice
 * (portable and AVX2, DSP__KERNEL; both with separate float roundings, so
 * they give the same mesh); terrain.c checks the arguments, splits large
 * grids and picks the build.
 *
 * The mesh is a half-edge triangle soup in flat arrays: triangle t has
 * vertices v[3t..3t+2], counter-clockwise in (x right, y down) as orient()
 * counts it (orient > 0), and half-edge e = 3t + k runs from v[e] to
 * v[next(e)]; twin[e] is the half-edge the other way in the neighbour, or -1
 * on the border. Every triangle over the bound is in a max-heap keyed by its
 * worst error, with that point as its candidate. Slots of dead triangles are
 * reused, so memory follows the live mesh.
 *
 * Scanning a triangle visits its grid points row by row over an exact span
 * from integer edge functions (closed: points on an edge count), so every
 * point is seen by each triangle that covers it. */
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "core/limits.h"
#include "core/simd.h"
#include "pipeline.h"
#include "terrain/terrain.h"

/* Errors below this are rounding (a plane through three points evaluated
 * in float at one of them): they never make a candidate. */
#define TOL 1e-6f
/* Holes of more vertices than this are left alone (rare: a vertex of high
 * degree), so the tables of a hole stay small. */
#define KMAX 16

typedef struct heap_item { float e; int32_t t; } heap_item;

typedef struct list { int32_t *a; uint32_t n, cap; } list;

typedef struct tin {
    dsp__heights h;
    int nx, ny;
    int32_t *px, *py;        /* vertices */
    int32_t *vhe;            /* a half-edge leaving each vertex; -1: removed */
    uint32_t nv, vcap;
    int32_t *v, *twin;       /* 3 a triangle slot */
    int32_t *cand;           /* worst grid point (y * nx + x), -1: none */
    float *err;
    int32_t *hpos;           /* index in heap, -1: none */
    uint8_t *pend;
    uint32_t nslot, tcap;
    heap_item *heap; uint32_t nheap;
    list freel;              /* dead triangle slots */
    list pending;            /* triangles changed since the last flush */
    list stack;              /* edges to legalize */
    uint32_t ntris, nverts;  /* live */
    float qbound;            /* triangles with err <= qbound are not queued */
    int decimated;           /* the mesh is no longer Delaunay: no flips */
    int delaunay;            /* keep it Delaunay: a hole takes only triangles whose circle is empty */
    int oom;
} tin;

static inline int nxt(int e) { return e - e % 3 + (e + 1) % 3; }
static inline int prv(int e) { return e - e % 3 + (e + 2) % 3; }

static inline int64_t orient(const tin *m, int a, int b, int c)
{
    return (int64_t)(m->px[b] - m->px[a]) * (m->py[c] - m->py[a]) -
           (int64_t)(m->py[b] - m->py[a]) * (m->px[c] - m->px[a]);
}

static inline int64_t orient_pt(const tin *m, int a, int b, int x, int y)
{
    return (int64_t)(m->px[b] - m->px[a]) * (y - m->py[a]) - (int64_t)(m->py[b] - m->py[a]) * (x - m->px[a]);
}

static inline float hat(const tin *m, int x, int y) { return dsp__height_at(&m->h, x, y); }

/* ---- growing arrays ---- */

static int resize(void *pp, uint64_t bytes)
{
    void **p = pp, *q = dsp__realloc_big(*p, bytes);
    if (!q) return 0;
    *p = q;
    return 1;
}

/* Capacities double from 4096, and jump from 32 Ki to 1 Mi entries: an
 * array that has grown that far is likely to grow on, and from a 4 MB
 * (int32) one up it sits in huge pages (dsp__malloc_big), where small pages
 * would cost a fault each 4 KiB. Smaller ones stay in small pages: a huge
 * page barely used costs more to clear than the faults it saves. Pages
 * never written cost nothing. */
static uint64_t next_capacity(uint64_t cap)
{
    if (!cap) return 4096;
    return cap >= (1u << 15) && cap < (1u << 20) ? 1u << 20 : 2 * cap;
}

/* Room for `need` vertices: capacity doubles, checked against the budget. */
static int grow_points(tin *m, uint32_t need)
{
    if (need <= m->vcap) return 1;
    uint64_t c = next_capacity(m->vcap);
    while (c < need) c *= 2;
    if (!dsp__fits_memory(c * 12) || !resize(&m->px, c * 4) || !resize(&m->py, c * 4) || !resize(&m->vhe, c * 4))
        return 0;
    m->vcap = (uint32_t)c;
    return 1;
}

/* Room for `need` triangle slots, in every per-slot array. */
static int grow_slots(tin *m, uint32_t need)
{
    if (need <= m->tcap) return 1;
    uint64_t c = next_capacity(m->tcap);
    while (c < need) c *= 2;
    if (c > UINT32_MAX / 3 || !dsp__fits_memory(c * 45)) return 0;
    if (!resize(&m->v, c * 12) || !resize(&m->twin, c * 12) || !resize(&m->cand, c * 4) ||
        !resize(&m->err, c * 4) || !resize(&m->hpos, c * 4) || !resize(&m->pend, c) || !resize(&m->heap, c * 8))
        return 0;
    m->tcap = (uint32_t)c;
    return 1;
}

static int add_point(tin *m, int x, int y)
{
    if (!grow_points(m, m->nv + 1)) { m->oom = 1; return -1; }
    m->px[m->nv] = x;
    m->py[m->nv] = y;
    m->vhe[m->nv] = -1;
    m->nverts++;
    return (int)m->nv++;
}

/* A triangle slot, reused or new; not yet in the heap. */
static int new_slot(tin *m)
{
    int t;
    if (m->freel.n) {
        t = m->freel.a[--m->freel.n];
    } else {
        if (!grow_slots(m, m->nslot + 1)) { m->oom = 1; return -1; }
        t = (int)m->nslot++;
    }
    m->hpos[t] = -1;
    m->pend[t] = 0;
    return t;
}

/* ---- the heap of triangles by error ---- */

/* Keys sit in the heap itself: sifting reads no other array. */
static inline void heap_put(tin *m, uint32_t i, heap_item it)
{
    m->heap[i] = it;
    m->hpos[it.t] = (int32_t)i;
}

static void heap_sift(tin *m, uint32_t i)
{
    heap_item it = m->heap[i];
    while (i > 0) {                    /* up */
        uint32_t p = (i - 1) / 2;
        if (m->heap[p].e >= it.e) break;
        heap_put(m, i, m->heap[p]);
        i = p;
    }
    for (;;) {                         /* down */
        uint32_t l = 2 * i + 1, b = l;
        if (l >= m->nheap) break;
        if (l + 1 < m->nheap && m->heap[l + 1].e > m->heap[l].e) b = l + 1;
        if (m->heap[b].e <= it.e) break;
        heap_put(m, i, m->heap[b]);
        i = b;
    }
    heap_put(m, i, it);
}

static void heap_remove(tin *m, int t);

/* Queues triangle t with its error, or moves it to its new place. A
 * triangle already within the bound will never be split: it stays out, and
 * the heap holds only the work left. */
static void heap_set(tin *m, int t)
{
    if (!(m->err[t] > m->qbound)) { heap_remove(m, t); return; }
    if (m->hpos[t] < 0) m->hpos[t] = (int32_t)m->nheap++;
    uint32_t i = (uint32_t)m->hpos[t];
    m->heap[i] = (heap_item){m->err[t], t};
    heap_sift(m, i);
}

static void heap_remove(tin *m, int t)
{
    int32_t i = m->hpos[t];
    if (i < 0) return;
    m->hpos[t] = -1;
    uint32_t last = --m->nheap;
    if ((uint32_t)i == last) return;
    heap_put(m, (uint32_t)i, m->heap[last]);
    heap_sift(m, (uint32_t)i);
}

static inline float heap_top(const tin *m) { return m->nheap ? m->heap[0].e : 0.0f; }

/* ---- scanning a triangle ---- */

static inline int32_t floordiv(int32_t a, int32_t b) { int32_t q = a / b; return q - (a % b != 0 && a < 0); }

static inline float hmax(v8f v)
{
    v8f s = __builtin_shufflevector(v, v, 4, 5, 6, 7, 0, 1, 2, 3);
    v = v8f_select(s > v, s, v);
    s = __builtin_shufflevector(v, v, 2, 3, 0, 1, 6, 7, 4, 5);
    v = v8f_select(s > v, s, v);
    return v[1] > v[0] ? v[1] : v[0];
}

typedef uint16_t v8h __attribute__((vector_size(16)));

/* Eight heights from offset `at` of the map (all readable), floats or
 * samples converted as dsp__sample16() does, to the bit. */
static inline v8f load8(const dsp__heights *h, ptrdiff_t at)
{
    v8f v;
    if (!h->u16) {
        memcpy(&v, h->f + at, sizeof v);
        return v;
    }
    v8h s;
    memcpy(&s, h->u16 + at, sizeof s);
    return (__builtin_convertvector(s, v8f) - h->lo) * h->k;
}

/* The row maximum of |z + gx i - r[i]|, i < n, r the n heights from offset
 * `at`, eight points at a time (a last partial block overlaps the one
 * before it); each lane computes z + gx i as the scalar search in
 * row_argmax() does, so that search finds the maximum again bit for bit. */
static inline float row_max(const dsp__heights *h, ptrdiff_t at, int n, float z, float gx)
{
    v8f vmax = v8f_set1(0.0f), vi = {0, 1, 2, 3, 4, 5, 6, 7}, vz = v8f_set1(z), vg = v8f_set1(gx);
    int i = 0;
    for (; i + 8 <= n; i += 8) {
        v8f e = v8f_abs(vz + vg * vi - load8(h, at + i));
        vmax = v8f_select(e > vmax, e, vmax);
        vi += 8.0f;
    }
    if (i < n && n >= 8) {
        v8f vt = (v8f){0, 1, 2, 3, 4, 5, 6, 7} + (float)(n - 8);
        v8f e = v8f_abs(vz + vg * vt - load8(h, at + n - 8));
        vmax = v8f_select(e > vmax, e, vmax);
        i = n;
    }
    float best = hmax(vmax);
    for (; i < n; i++) {
        float e = fabsf(z + gx * (float)i - dsp__height_off(h, at + i));
        best = e > best ? e : best;
    }
    return best;
}

static inline int row_argmax(const dsp__heights *h, ptrdiff_t at, int n, float z, float gx, float best)
{
    for (int i = 0; i < n; i++)
        if (fabsf(z + gx * (float)i - dsp__height_off(h, at + i)) == best) return i;
    return 0;
}

/* The plane through triangle (a, b, c), twice whose area is det > 0:
 * z = za + gx (x - xa) + gy (y - ya). */
typedef struct plane { int a, b, c, xa, ya; int64_t det; double za, gx, gy; } plane;

static plane plane_of(const tin *m, int a, int b, int c, int64_t det)
{
    plane P = {a, b, c, m->px[a], m->py[a], det, hat(m, m->px[a], m->py[a]), 0, 0};
    double zb = hat(m, m->px[b], m->py[b]) - P.za, zc = hat(m, m->px[c], m->py[c]) - P.za, inv = 1.0 / (double)det;
    P.gx = (zb * (m->py[c] - P.ya) - zc * (m->py[b] - P.ya)) * inv;
    P.gy = (zc * (m->px[b] - P.xa) - zb * (m->px[c] - P.xa)) * inv;
    return P;
}

/* scan() of a box up to 8 points wide: each row's points in eight lanes,
 * the three edge values of every lane stepped together, points outside
 * masked to error 0. */
static float scan_narrow(const tin *m, const plane *P, int x0, int x1, int y0, int y1, const int32_t A[3],
                         const int32_t B[3], const int32_t dB[3], float bound, int32_t *where)
{
    const v8i lane = {0, 1, 2, 3, 4, 5, 6, 7}, inbox = lane <= x1 - x0;
    /* Edge values in uint32 lanes, read as int32 for the sign (they stay in
     * int32 range): GCC 12 miscompiles these signed vector adds under
     * -fsanitize=signed-integer-overflow (the CI's UBSan build), as in
     * raster_loop.h; here the portable build looped, reinserting a vertex. */
    const v8u xs = (v8u)(lane + x0);
    v8u e0 = (uint32_t)A[0] * xs + (uint32_t)B[0], e1 = (uint32_t)A[1] * xs + (uint32_t)B[1];
    v8u e2 = (uint32_t)A[2] * xs + (uint32_t)B[2];
    const uint32_t d0 = (uint32_t)dB[0], d1 = (uint32_t)dB[1], d2 = (uint32_t)dB[2];
    const v8f vl = {0, 1, 2, 3, 4, 5, 6, 7}, vg = v8f_set1((float)P->gx);
    /* eight floats from x0 stay inside the map when the row has them, or the
     * next row does (past the row's end, masked) */
    int direct = x0 + 8 <= m->nx, wide = m->nx >= 8;
    float best = 0.0f;
    for (int y = y0; y <= y1; y++) {
        v8i ok = ((v8i)(e0 | e1 | e2) >= 0) & inbox;
        e0 += d0; e1 += d1; e2 += d2;
        if (!v8i_any(ok)) continue;
        v8f hv;
        const ptrdiff_t at = (ptrdiff_t)y * m->h.stride + x0;
        if (direct || (wide && y + 1 < m->ny)) {
            hv = load8(&m->h, at);
        } else {
            float buf[8] = {0};
            for (int i = 0; i <= x1 - x0; i++) buf[i] = dsp__height_off(&m->h, at + i);
            memcpy(&hv, buf, sizeof hv);
        }
        float z = (float)(P->za + P->gx * (double)(x0 - P->xa) + P->gy * (double)(y - P->ya));
        v8f e = (v8f)((v8i)v8f_abs(v8f_set1(z) + vg * vl - hv) & ok);
        float rb = hmax(e);
        if (rb > best) {
            int l = 0;
            while (e[l] != rb) l++;
            *where = (int32_t)(y * m->nx + x0 + l);
            best = rb;
            if (best > bound) break;
        }
    }
    return best;
}

/* Max error over the grid points of the triangle of plane T, and the
 * point where it is. Stops early once it passes `bound`: the result is then
 * above bound but not the maximum.
 *
 * A point is inside edge p -> q when (qx - px)(y - py) - (qy - py)(x - px)
 * = A x + B(y) >= 0. Coordinates are below 2^14, so |B| < 2^29 and every
 * edge value fits int32. Boxes up to 8 points wide test the edges in eight
 * lanes; wider ones divide for the exact span of each row.
 *
 * Callers skip triangles whose twice-area is 1: by Pick's theorem they hold
 * no grid point but their vertices, which are exact (the common case where
 * a map stays dense), so their error is 0. */
static float scan(const tin *m, const plane *T, float bound, int32_t *cand)
{
    const plane P = *T;
    int a = P.a, b = P.b, c = P.c;
    int xa = m->px[a], ya = m->py[a], xb = m->px[b], yb = m->py[b], xc = m->px[c], yc = m->py[c];
    int y0 = ya < yb ? (ya < yc ? ya : yc) : (yb < yc ? yb : yc);
    int y1 = ya > yb ? (ya > yc ? ya : yc) : (yb > yc ? yb : yc);
    int x0 = xa < xb ? (xa < xc ? xa : xc) : (xb < xc ? xb : xc);
    int x1 = xa > xb ? (xa > xc ? xa : xc) : (xb > xc ? xb : xc);
    const int px[3] = {xa, xb, xc}, py[3] = {ya, yb, yc};
    int32_t A[3], B[3], dB[3];
    for (int k = 0; k < 3; k++) {
        int q = (k + 1) % 3;
        A[k] = -(py[q] - py[k]);
        dB[k] = px[q] - px[k];
        B[k] = dB[k] * (y0 - py[k]) + (py[q] - py[k]) * px[k];
    }
    float best = 0.0f, gxf = (float)P.gx;
    int32_t where = -1;
    if (x1 - x0 < 8) {
        best = scan_narrow(m, &P, x0, x1, y0, y1, A, B, dB, bound, &where);
        if (best < TOL) { best = 0.0f; where = -1; }
        *cand = where;
        return best;
    }
    for (int y = y0; y <= y1; y++) {
        int lo = x0, hi = x1;
        for (int k = 0; k < 3; k++) {
            if (A[k] > 0) { int32_t l = -floordiv(B[k], A[k]); if (l > lo) lo = l; }      /* x >= ceil(-B / A) */
            else if (A[k] < 0) { int32_t h = floordiv(B[k], -A[k]); if (h < hi) hi = h; } /* x <= floor(B / -A) */
            else if (B[k] < 0) { lo = 1; hi = 0; }
            B[k] += dB[k];
        }
        if (lo > hi) continue;
        int n = hi - lo + 1;
        const ptrdiff_t at = (ptrdiff_t)y * m->h.stride + lo;
        float z = (float)(P.za + P.gx * (double)(lo - xa) + P.gy * (double)(y - ya));
        float rb = row_max(&m->h, at, n, z, gxf);
        if (rb > best) {
            where = (int32_t)(y * m->nx + lo + row_argmax(&m->h, at, n, z, gxf, rb));
            best = rb;
            if (best > bound) break;
        }
    }
    if (best < TOL) { best = 0.0f; where = -1; }
    *cand = where;
    return best;
}

/* ---- building triangles ---- */

static void set_tri(tin *m, int t, int a, int b, int c)
{
    m->v[3 * t] = a; m->v[3 * t + 1] = b; m->v[3 * t + 2] = c;
    m->vhe[a] = 3 * t; m->vhe[b] = 3 * t + 1; m->vhe[c] = 3 * t + 2;
}

static inline void link(tin *m, int e, int f)
{
    m->twin[e] = f;
    if (f >= 0) m->twin[f] = e;
}

static int push(tin *m, list *l, int32_t x)
{
    if (l->n == l->cap) {
        uint32_t c = l->cap ? 2 * l->cap : 256;
        if (!resize(&l->a, (uint64_t)c * 4)) { m->oom = 1; return 0; }
        l->cap = c;
    }
    l->a[l->n++] = x;
    return 1;
}

static void mark(tin *m, int t)
{
    if (m->pend[t]) return;
    m->pend[t] = 1;
    push(m, &m->pending, t);
}

static int push_edge(tin *m, int e) { return push(m, &m->stack, e); }

static int incircle(const tin *m, int a, int b, int c, int d)
{
    int64_t adx = m->px[a] - m->px[d], ady = m->py[a] - m->py[d];
    int64_t bdx = m->px[b] - m->px[d], bdy = m->py[b] - m->py[d];
    int64_t cdx = m->px[c] - m->px[d], cdy = m->py[c] - m->py[d];
    int64_t ad = adx * adx + ady * ady, bd = bdx * bdx + bdy * bdy, cd = cdx * cdx + cdy * cdy;
    return adx * (bdy * cd - bd * cdy) - ady * (bdx * cd - bd * cdx) + ad * (bdx * cdy - bdy * cdx) > 0;
}

/* Restores the Delaunay property around a new point: each stacked edge has
 * the new point opposite it; flip while the far vertex is in the circle.
 * Not after decimation: its triangles were chosen for their error, and
 * flipping them back towards Delaunay would raise it. */
static void legalize(tin *m)
{
    if (m->decimated) m->stack.n = 0;
    while (m->stack.n) {
        int e = m->stack.a[--m->stack.n], f = m->twin[e];
        if (f < 0) continue;
        int t = e / 3, u = f / 3;
        int a = m->v[e], b = m->v[nxt(e)], c = m->v[prv(e)], d = m->v[prv(f)];
        if (!incircle(m, a, b, c, d)) continue;   /* Delaunay: then the pair is convex */
        int xbc = m->twin[nxt(e)], xca = m->twin[prv(e)], xad = m->twin[nxt(f)], xdb = m->twin[prv(f)];
        set_tri(m, t, a, d, c);
        set_tri(m, u, d, b, c);
        link(m, 3 * t, xad); link(m, 3 * t + 1, 3 * u + 2); link(m, 3 * t + 2, xca);
        link(m, 3 * u, xdb); link(m, 3 * u + 1, xbc);
        mark(m, t); mark(m, u);
        if (!push_edge(m, 3 * t) || !push_edge(m, 3 * u)) return;
    }
}

/* Inserts vertex p, which lies in triangle t (closed). */
static void insert(tin *m, int t, int p)
{
    int e0 = 3 * t, on = -1;
    for (int k = 0; k < 3; k++)
        if (orient(m, m->v[e0 + k], m->v[e0 + (k + 1) % 3], p) == 0) on = e0 + k;
    if (on < 0) {                      /* inside: three triangles */
        int a = m->v[e0], b = m->v[e0 + 1], c = m->v[e0 + 2];
        int xab = m->twin[e0], xbc = m->twin[e0 + 1], xca = m->twin[e0 + 2];
        int t1 = new_slot(m), t2 = new_slot(m);
        if (t1 < 0 || t2 < 0) return;
        set_tri(m, t, a, b, p); set_tri(m, t1, b, c, p); set_tri(m, t2, c, a, p);
        link(m, 3 * t, xab); link(m, 3 * t + 1, 3 * t1 + 2); link(m, 3 * t + 2, 3 * t2 + 1);
        link(m, 3 * t1, xbc); link(m, 3 * t1 + 1, 3 * t2 + 2);
        link(m, 3 * t2, xca);
        mark(m, t); mark(m, t1); mark(m, t2);
        m->ntris += 2;
        if (push_edge(m, 3 * t) && push_edge(m, 3 * t1)) push_edge(m, 3 * t2);
    } else {                           /* on edge a -> b: split it, and the neighbour's */
        int e = on, f = m->twin[e];
        int a = m->v[e], b = m->v[nxt(e)], c = m->v[prv(e)];
        int xbc = m->twin[nxt(e)], xca = m->twin[prv(e)];
        int t1 = new_slot(m);
        if (t1 < 0) return;
        set_tri(m, t, a, p, c); set_tri(m, t1, p, b, c);
        link(m, 3 * t + 1, 3 * t1 + 2); link(m, 3 * t + 2, xca); link(m, 3 * t1 + 1, xbc);
        mark(m, t); mark(m, t1);
        m->ntris += 1;
        if (f < 0) {
            m->twin[3 * t] = -1;
            m->twin[3 * t1] = -1;
            if (push_edge(m, 3 * t + 2)) push_edge(m, 3 * t1 + 1);
        } else {
            int u = f / 3, d = m->v[prv(f)];
            int xad = m->twin[nxt(f)], xdb = m->twin[prv(f)];
            int u1 = new_slot(m);
            if (u1 < 0) return;
            set_tri(m, u, b, p, d); set_tri(m, u1, p, a, d);
            link(m, 3 * u, 3 * t1); link(m, 3 * u + 1, 3 * u1 + 2); link(m, 3 * u + 2, xdb);
            link(m, 3 * u1, 3 * t); link(m, 3 * u1 + 1, xad);
            mark(m, u); mark(m, u1);
            m->ntris += 1;
            if (push_edge(m, 3 * t + 2) && push_edge(m, 3 * t1 + 1) && push_edge(m, 3 * u + 2)) push_edge(m, 3 * u1 + 1);
        }
    }
    legalize(m);
}

/* Scans every triangle changed since the last flush and queues it. */
static void flush(tin *m)
{
    for (uint32_t k = 0; k < m->pending.n; k++) {
        int t = m->pending.a[k];
        m->pend[t] = 0;
        if (m->v[3 * t] < 0) continue;
        int a = m->v[3 * t], b = m->v[3 * t + 1], c = m->v[3 * t + 2];
        int64_t det = orient(m, a, b, c);
        m->cand[t] = -1;
        m->err[t] = 0.0f;
        if (det > 1) {                 /* see scan() */
            plane P = plane_of(m, a, b, c, det);
            m->err[t] = scan(m, &P, FLT_MAX, &m->cand[t]);
        }
        heap_set(m, t);
    }
    m->pending.n = 0;
}

/* ---- removing a vertex ---- */

/* The hole a removed vertex leaves is its ring polygon q[0..k-1]. It is
 * retriangulated by a memoised search over sub-chains q[i..j] (each closed
 * by the chord q[i] q[j]) for the first triangulation within the bound (the
 * least largest error, by dynamic programming over every split, removed
 * 0.2% more vertices for 9% more CPU at GEBCO E 0.003). No diagonal test is
 * needed: the triangles of any such decomposition sum, as oriented chains,
 * to the ring, so their winding numbers sum to the ring's (1 inside, 0
 * outside); when every one is strictly counter-clockwise, each point of the
 * hole is covered exactly once and nothing outside it is. */
typedef struct hole {
    int k;
    int q[KMAX];             /* the ring, counter-clockwise */
    int tri[KMAX];           /* the old triangle (v, q[i], q[i+1]) */
    int out[KMAX];           /* twin of the ring edge q[i] -> q[i+1] */
    uint8_t memo[KMAX][KMAX]; /* fits(i, j): 0 not yet asked, 1 yes, 2 no */
    int8_t split[KMAX][KMAX];
    float terr[KMAX][KMAX];  /* error and candidate of triangle (i, split, j) */
    int32_t tcand[KMAX][KMAX];
} hole;

/* The ring around interior vertex v; 0 on the border or over KMAX. */
static int ring(const tin *m, int v, hole *H)
{
    int e = m->vhe[v], start = e, k = 0;
    do {
        if (k == KMAX) return 0;
        H->q[k] = m->v[nxt(e)];
        H->tri[k] = e / 3;
        H->out[k] = m->twin[nxt(e)];
        k++;
        e = m->twin[prv(e)];
        if (e < 0) return 0;
    } while (e != start);
    H->k = k;
    return 1;
}

/* Writes the triangles of q[i..j] into the old slots, in order. */
static void emit(tin *m, const hole *H, int i, int j, int *ns)
{
    if (j - i < 2) return;
    int s = H->split[i][j];
    emit(m, H, i, s, ns);
    emit(m, H, s, j, ns);
    int t = H->tri[(*ns)++];
    set_tri(m, t, H->q[i], H->q[s], H->q[j]);
    m->cand[t] = H->tcand[i][j];
    m->err[t] = H->terr[i][j];
}

/* Up to eight probe points, one a lane: where the error was worst before,
 * so most triangles that would fail their scan fail here first. */
typedef struct probes { v8i x, y, used; v8f h; } probes;

/* Whether triangle (a, b, c), twice whose area is det > 0, is over a probe
 * point with an error above lim there. The plane's height at a point is
 * the blend of the corners' by the point's three edge values (integers,
 * exact), over det; in float, with a margin far above its rounding: a probe
 * only spares a scan, it never decides the bound. */
static int fails_probe(const tin *m, int a, int b, int c, int64_t det, const probes *pr, float lim)
{
    const int idx[4] = {a, b, c, a};
    v8i in = pr->used, w[3];
    for (int k = 0; k < 3; k++) {     /* (qx - px)(y - py) - (qy - py)(x - px) >= 0 */
        int px = m->px[idx[k]], py = m->py[idx[k]], qx = m->px[idx[k + 1]], qy = m->py[idx[k + 1]];
        w[k] = v8i_set1(qx - px) * (pr->y - py) - v8i_set1(qy - py) * (pr->x - px);
        in &= w[k] >= 0;
    }
    if (!v8i_any(in)) return 0;
    /* edge k runs from corner k to k + 1: its value weighs corner k + 2 */
    v8f zd = __builtin_convertvector(w[1], v8f) * hat(m, m->px[a], m->py[a]) +
             __builtin_convertvector(w[2], v8f) * hat(m, m->px[b], m->py[b]) +
             __builtin_convertvector(w[0], v8f) * hat(m, m->px[c], m->py[c]);
    float fd = (float)det;
    return v8i_any(in & (v8f_abs(zd - pr->h * fd) > (lim + 1e-5f) * fd));
}

/* Whether no other vertex of the ring lies strictly inside the circle of
 * q[i] q[s] q[j]: a hole triangulated by such triangles alone leaves the
 * whole mesh Delaunay (the triangulation outside the ring does not change,
 * and inside it is the ring's own Delaunay triangulation). */
static int empty_circle(const tin *m, const hole *H, int i, int s, int j)
{
    for (int t = 0; t < H->k; t++)
        if (t != i && t != s && t != j && incircle(m, H->q[i], H->q[s], H->q[j], H->q[t])) return 0;
    return 1;
}

/* Whether q[i..j] can be triangulated within bound, and then how
 * (H->split): the first split s that works, depth first, each sub-chain
 * asked once. A triangle must be counter-clockwise (see hole), Delaunay
 * when asked, and pass the probes before its sub-chains are asked, and
 * they must fit before it is scanned: the cheap tests first. */
static int fits(const tin *m, hole *H, int i, int j, const probes *pr, float bound)
{
    if (j - i < 2) return 1;
    if (H->memo[i][j]) return H->memo[i][j] == 1;
    for (int s = i + 1; s < j; s++) {
        int a = H->q[i], b = H->q[s], c = H->q[j];
        int64_t det = orient(m, a, b, c);
        if (det <= 0 || (m->delaunay && !empty_circle(m, H, i, s, j))) continue;
        if (det > 1 && fails_probe(m, a, b, c, det, pr, bound)) continue;
        if (!fits(m, H, i, s, pr, bound) || !fits(m, H, s, j, pr, bound)) continue;
        int32_t cand = -1;
        float e = 0.0f;
        if (det > 1) {                 /* see scan() */
            plane P = plane_of(m, a, b, c, det);
            e = scan(m, &P, bound, &cand);
            if (e > bound) continue;
        }
        H->split[i][j] = (int8_t)s;
        H->tcand[i][j] = cand;
        H->terr[i][j] = e;
        H->memo[i][j] = 1;
        return 1;
    }
    H->memo[i][j] = 2;
    return 0;
}

/* Removes interior vertex v if its hole can be triangulated within bound. */
static int try_remove(tin *m, int v, float bound, hole *H)
{
    if (!ring(m, v, H)) return 0;
    /* probes: v's own point, where the error was worst once, and the worst
     * points of the old triangles; they reject most triangles unscanned */
    int k = H->k, np = 0;
    probes pr = {{0}, {0}, {0}, {0}};
    for (int i = -1; i < k && np < 8; i++) {
        int32_t c = i < 0 ? m->py[v] * m->nx + m->px[v] : m->cand[H->tri[i]];
        if (c < 0) continue;
        pr.x[np] = c % m->nx;
        pr.y[np] = c / m->nx;
        pr.h[np] = hat(m, pr.x[np], pr.y[np]);
        pr.used[np++] = -1;
    }
    memset(H->memo, 0, sizeof H->memo);
    if (!fits(m, H, 0, k - 1, &pr, bound)) return 0;
    for (int i = 0; i < k; i++) heap_remove(m, H->tri[i]);
    int ns = 0;
    emit(m, H, 0, k - 1, &ns);
    /* ring edges link to the outside, each diagonal to its other side */
    for (int n = 0; n < k - 2; n++) {
        int t = H->tri[n];
        for (int s = 0; s < 3; s++) {
            int e = 3 * t + s, a = m->v[e], b = m->v[nxt(e)], ia = 0;
            while (H->q[ia] != a) ia++;
            if (H->q[(ia + 1) % k] == b) { link(m, e, H->out[ia]); continue; }
            for (int n2 = n + 1; n2 < k - 2; n2++)
                for (int s2 = 0; s2 < 3; s2++) {
                    int f = 3 * H->tri[n2] + s2;
                    if (m->v[f] == b && m->v[nxt(f)] == a) link(m, e, f);
                }
        }
        heap_set(m, t);
    }
    for (int n = k - 2; n < k; n++) {
        m->v[3 * H->tri[n]] = -1;
        push(m, &m->freel, H->tri[n]);
    }
    m->vhe[v] = -1;
    m->ntris -= 2;
    m->nverts--;
    return 1;
}

static uint64_t morton(uint32_t x, uint32_t y)
{
    uint64_t k = 0;
    for (int b = 0; b < 15; b++) k |= (uint64_t)((x >> b) & 1) << (2 * b) | (uint64_t)((y >> b) & 1) << (2 * b + 1);
    return k;
}

/* The live vertices along a Z curve over the grid: keys (Z index << 32 | v)
 * sorted by their Z index in two stable 16-bit passes. Decimation in this
 * order keeps 1% fewer vertices than in rows of blocks, or in the order of
 * insertion at tight bounds. */
static uint32_t *z_order(const tin *m, uint32_t *count)
{
    uint64_t *key = dsp__malloc_big(sizeof *key * (m->nv ? m->nv : 1)), *tmp = dsp__malloc_big(sizeof *tmp * (m->nv ? m->nv : 1));
    uint32_t *hist = dsp__malloc_big(sizeof *hist << 16), n = 0;
    if (!key || !tmp || !hist) { free(key); free(tmp); free(hist); return NULL; }
    for (uint32_t v = 0; v < m->nv; v++)
        if (m->vhe[v] >= 0) key[n++] = morton((uint32_t)m->px[v], (uint32_t)m->py[v]) << 32 | v;
    for (int shift = 32; shift < 64; shift += 16) {
        memset(hist, 0, sizeof *hist << 16);
        for (uint32_t i = 0; i < n; i++) hist[(key[i] >> shift) & 0xffff]++;
        for (uint32_t b = 0, sum = 0; b < 1u << 16; b++) { uint32_t c = hist[b]; hist[b] = sum; sum += c; }
        for (uint32_t i = 0; i < n; i++) tmp[hist[(key[i] >> shift) & 0xffff]++] = key[i];
        uint64_t *t = key; key = tmp; tmp = t;
    }
    uint32_t *order = (uint32_t *)tmp;
    for (uint32_t i = 0; i < n; i++) order[i] = (uint32_t)key[i];
    free(key);
    free(hist);
    *count = n;
    return order;
}

/* Renumbers the live triangles so that those around vertices near each
 * other on the grid sit near each other in memory, and returns the
 * vertices in that order: greedy insertion leaves both in random order, and
 * walking rings in it misses the cache at every step. */
static uint32_t *reorder(tin *m)
{
    uint32_t n = 0, *order = z_order(m, &n);
    int32_t *perm = dsp__malloc_big(sizeof *perm * (m->nslot ? m->nslot : 1));
    uint8_t *moved = dsp__malloc_big(m->nslot ? m->nslot : 1);
    uint32_t next = 0;
    if (!order || !perm || !moved) {
        free(order); free(perm); free(moved);
        return NULL;
    }
    memset(perm, 0xff, sizeof *perm * m->nslot);
    for (uint32_t i = 0; i < n; i++) {           /* each vertex's triangles, in ring order */
        int v = (int)order[i], e = m->vhe[v], start = e, f;
        do {
            if (perm[e / 3] < 0) perm[e / 3] = (int32_t)next++;
            f = m->twin[prv(e)];
            e = f;
        } while (f >= 0 && e != start);
        e = f < 0 ? m->twin[start] : -1;         /* on the border: the other way too */
        while (e >= 0) {
            e = nxt(e);
            if (perm[e / 3] < 0) perm[e / 3] = (int32_t)next++;
            e = m->twin[e];
        }
    }
    /* In place, so that the arrays are not held twice (a third of the
     * triangulator's peak): the twins renumbered, then every live slot t
     * moved to perm[t] along its cycle (a dead slot, or one already moved
     * from, ends a cycle); perm is of the slots as they were. */
    for (uint32_t t = 0; t < m->nslot; t++)
        for (int k = 0; k < 3 && perm[t] >= 0; k++) {
            int f = m->twin[3 * t + k];
            m->twin[3 * t + k] = f < 0 ? -1 : 3 * perm[f / 3] + f % 3;
        }
    memset(moved, 0, m->nslot);
    for (uint32_t t = 0; t < m->nslot; t++) {
        if (perm[t] < 0 || moved[t]) continue;
        int32_t v[3], tw[3], c = m->cand[t];
        float e = m->err[t];
        memcpy(v, m->v + 3 * t, sizeof v);
        memcpy(tw, m->twin + 3 * t, sizeof tw);
        moved[t] = 1;
        for (uint32_t u = (uint32_t)perm[t];;) {
            int carry = perm[u] >= 0 && !moved[u];   /* u's own row still to move: pick it up */
            int32_t v2[3], tw2[3], c2 = m->cand[u];
            float e2 = m->err[u];
            uint32_t to = carry ? (uint32_t)perm[u] : 0;
            if (carry) {
                memcpy(v2, m->v + 3 * u, sizeof v2);
                memcpy(tw2, m->twin + 3 * u, sizeof tw2);
                moved[u] = 1;
            }
            memcpy(m->v + 3 * u, v, sizeof v);
            memcpy(m->twin + 3 * u, tw, sizeof tw);
            m->cand[u] = c;
            m->err[u] = e;
            if (!carry) break;
            memcpy(v, v2, sizeof v);
            memcpy(tw, tw2, sizeof tw);
            c = c2;
            e = e2;
            u = to;
        }
    }
    free(moved);
    m->nslot = next;
    m->freel.n = 0;
    m->nheap = 0;
    for (uint32_t t = 0; t < next; t++) {
        for (int k = 0; k < 3; k++) m->vhe[m->v[3 * t + k]] = (int32_t)(3 * t + (uint32_t)k);
        m->pend[t] = 0;
        m->hpos[t] = -1;
        if (m->err[t] > m->qbound) {
            m->hpos[t] = (int32_t)m->nheap;
            m->heap[m->nheap++] = (heap_item){m->err[t], (int32_t)t};
        }
    }
    for (uint32_t i = m->nheap / 2; i-- > 0;) heap_sift(m, i);
    free(perm);
    return order;
}

/* Tries each of the n vertices of order once. A vertex whose ring a later
 * removal changes is not tried again: a second pass over those gave 3.4%
 * fewer triangles at GEBCO E 0.003 for 9% more CPU. */
static void decimate(tin *m, float bound, const uint32_t *order, uint32_t n)
{
    hole H;
    for (uint32_t i = 0; i < n; i++)
        if (m->vhe[order[i]] >= 0) try_remove(m, (int)order[i], bound, &H);
}

/* ---- borders of tiles ---- */

/* Douglas-Peucker on the polyline h[0], h[1], ... (n points) in double:
 * keep[i] marks the points kept, ends included, so that linear
 * interpolation between kept points is within bound at every point. The
 * result depends on these heights only, so both tiles of a border agree. */
static void simplify_line(const float *h, int n, double bound, uint8_t *keep, int *stack)
{
    memset(keep, 0, (size_t)n);
    keep[0] = keep[n - 1] = 1;
    int top = 0;
    stack[top++] = 0; stack[top++] = n - 1;
    while (top) {
        int j = stack[--top], i = stack[--top], at = -1;
        double zi = h[i], zj = h[j], worst = 0;
        for (int k = i + 1; k < j; k++) {
            double e = fabs(zi + (zj - zi) * (double)(k - i) / (double)(j - i) - h[k]);
            if (e > worst) { worst = e; at = k; }
        }
        if (worst > bound && at > 0) {
            keep[at] = 1;
            stack[top++] = i; stack[top++] = at;
            stack[top++] = at; stack[top++] = j;
        }
    }
}

/* The triangle whose border edge, at vertex v, holds point (x, y). */
static int border_triangle(const tin *m, int v, int x, int y)
{
    for (int dir = 0; dir < 2; dir++) {
        int e = m->vhe[v], start = e;
        do {
            for (int s = 0; s < 3; s++) {
                int f = 3 * (e / 3) + s, a = m->v[f], b = m->v[nxt(f)];
                if (m->twin[f] >= 0 || (a != v && b != v)) continue;
                if (orient_pt(m, a, b, x, y)) continue;
                if ((x - m->px[a]) * (x - m->px[b]) <= 0 && (y - m->py[a]) * (y - m->py[b]) <= 0) return e / 3;
            }
            int f = dir == 0 ? m->twin[prv(e)] : m->twin[e];
            if (f < 0) break;
            e = dir == 0 ? f : nxt(f);
        } while (e != start);
    }
    return -1;
}

/* Inserts the kept points of the four borders (the corners are in), each
 * next to the one before it on its side. They stay: decimation removes
 * interior vertices only, and insertion never needs a border point again,
 * since every border point is within the bound already. */
static int lock_border(tin *m, double bound)
{
    int nmax = m->nx > m->ny ? m->nx : m->ny;
    uint8_t *keep = malloc((size_t)nmax);
    int *stack = malloc(sizeof(int) * 4 * (size_t)nmax);
    float *line = malloc(sizeof(float) * (size_t)nmax);   /* a side's heights */
    struct { int x0, y0, dx, dy, n, from; } side[4] = {
        {0, 0, 1, 0, m->nx, 0}, {0, m->ny - 1, 1, 0, m->nx, 2}, {0, 0, 0, 1, m->ny, 0}, {m->nx - 1, 0, 0, 1, m->ny, 1}};
    for (int s = 0; s < 4 && keep && stack && line && !m->oom; s++) {
        for (int i = 0; i < side[s].n; i++) line[i] = hat(m, side[s].x0 + side[s].dx * i, side[s].y0 + side[s].dy * i);
        simplify_line(line, side[s].n, bound, keep, stack);
        int last = side[s].from;
        for (int i = 1; i + 1 < side[s].n && !m->oom; i++) {
            if (!keep[i]) continue;
            int x = side[s].x0 + side[s].dx * i, y = side[s].y0 + side[s].dy * i;
            int t = border_triangle(m, last, x, y), p = t < 0 ? -1 : add_point(m, x, y);
            if (p < 0) { m->oom = 1; break; }
            insert(m, t, p);
            last = p;
        }
    }
    int ok = keep && stack && line && !m->oom;
    free(keep); free(stack); free(line);
    return ok;
}

/* ---- the whole ---- */

static void tin_free(tin *m)
{
    free(m->px); free(m->py); free(m->vhe); free(m->v); free(m->twin); free(m->cand); free(m->err);
    free(m->hpos); free(m->pend); free(m->heap); free(m->freel.a); free(m->pending.a); free(m->stack.a);
}

/* Inserts worst candidates until the error is within bound or a budget is
 * reached. */
static void refine(tin *m, const dsp__terrain_desc *d, float bound, double e0)
{
    uint64_t step = 0;
    while (m->nheap && !m->oom) {
        int t = m->heap[0].t;
        if (!(m->err[t] > bound) || m->cand[t] < 0) break;
        if (d->max_triangles && m->ntris + 2 > d->max_triangles) break;
        if (d->max_vertices && m->nverts + 1 > d->max_vertices) break;
        int c = m->cand[t];
        int p = add_point(m, c % m->nx, c / m->nx);
        if (p < 0) break;
        insert(m, t, p);
        flush(m);
        if (d->progress && (++step & 0x3fff) == 0) {
            double f = 0;
            if (d->max_error > 0 && e0 > d->max_error)
                f = log(e0 / fmax(heap_top(m), d->max_error)) / log(e0 / d->max_error);
            if (d->max_triangles) f = fmax(f, (double)m->ntris / (double)d->max_triangles);
            if (d->max_vertices) f = fmax(f, (double)m->nverts / (double)d->max_vertices);
            d->progress(d->user, 0.9 * fmin(f, 1.0));
        }
    }
}

/* The live mesh as output arrays, vertices in insertion order. */
static int export(const tin *m, dsp__terrain *out)
{
    out->xy = dsp__malloc_big(sizeof(uint32_t) * 2 * (m->nverts ? m->nverts : 1));
    out->idx = dsp__malloc_big(sizeof(uint32_t) * 3 * (m->ntris ? m->ntris : 1));
    uint32_t *remap = dsp__malloc_big(sizeof(uint32_t) * m->nv);
    if (!out->xy || !out->idx || !remap) { free(remap); return 0; }
    uint32_t nv = 0, nt = 0;
    float worst = 0.0f;
    for (uint32_t v = 0; v < m->nv; v++) {
        if (m->vhe[v] < 0) continue;
        remap[v] = nv;
        out->xy[2 * nv] = (uint32_t)m->px[v];
        out->xy[2 * nv + 1] = (uint32_t)m->py[v];
        nv++;
    }
    for (uint32_t t = 0; t < m->nslot; t++) {
        if (m->v[3 * t] < 0) continue;
        out->idx[3 * nt] = remap[m->v[3 * t]];          /* reversed: y points up outside */
        out->idx[3 * nt + 1] = remap[m->v[3 * t + 2]];
        out->idx[3 * nt + 2] = remap[m->v[3 * t + 1]];
        nt++;
        worst = m->err[t] > worst ? m->err[t] : worst;
    }
    free(remap);
    out->nverts = nv;
    out->ntris = nt;
    out->max_error = worst;
    return 1;
}

/* The whole run on one piece (arguments checked by dsp__terrain_build):
 * DSP_OK, or DSP_ERR_NOMEM with nothing in out. */
dsp_result DSP__KERNEL(dsp__terrain_tin)(const dsp__terrain_desc *d, dsp__terrain *out)
{
    memset(out, 0, sizeof *out);
    int budget = d->max_triangles || d->max_vertices;
    tin m = {.h = d->h, .nx = d->nx, .ny = d->ny};
    /* A little under the bound asked: the heights are floats, scanned in
     * float, and the output is measured again in double by its readers. */
    float bound = 0.0f;
    if (d->max_error > 0) bound = (float)fmax(d->max_error - 2.0 * TOL, TOL);
    m.qbound = budget ? 0.0f : bound;
    /* A budget says how large the arrays grow: sized once, no copies on
     * the way (vertices are not reused, so the refill adds to those
     * inserted first: about the budget in all) */
    uint64_t most = d->max_triangles ? d->max_triangles : d->max_vertices ? 2ull * d->max_vertices : 0;
    uint64_t grid = 2ull * (uint64_t)(d->nx - 1) * (uint64_t)(d->ny - 1);   /* no more than the grid holds */
    most = most < grid ? most : grid;
    if (most && most < (1u << 26) && (!grow_points(&m, (uint32_t)most + 64) || !grow_slots(&m, (uint32_t)most + 64)))
        goto fail;
    int x1 = d->nx - 1, y1 = d->ny - 1;
    int p0 = add_point(&m, 0, 0), p1 = add_point(&m, x1, 0), p2 = add_point(&m, 0, y1), p3 = add_point(&m, x1, y1);
    int t0 = new_slot(&m), t1 = new_slot(&m);
    if (m.oom) goto fail;
    set_tri(&m, t0, p0, p1, p2);
    set_tri(&m, t1, p1, p3, p2);
    link(&m, 3 * t0, -1); link(&m, 3 * t0 + 2, -1); link(&m, 3 * t0 + 1, 3 * t1 + 2);
    link(&m, 3 * t1, -1); link(&m, 3 * t1 + 1, -1);
    m.ntris = 2;
    mark(&m, t0);
    mark(&m, t1);
    if (d->lock_border && !lock_border(&m, (double)bound - TOL)) goto fail;
    flush(&m);
    double e0 = heap_top(&m);
    /* Insert to the bound or the budget; remove every vertex the error
     * reached allows; with a budget, spend the room freed on new points,
     * which only lowers the error (kept only if it does). */
    refine(&m, d, bound, e0);
    if (d->delaunay && budget) {       /* as inserted: every flip kept it Delaunay */
        if (m.oom || !export(&m, out)) goto fail;
        goto done;
    }
    m.delaunay = d->delaunay;          /* then decimation keeps it so */
    float reached = heap_top(&m);
    if (budget && !m.oom && !export(&m, out)) m.oom = 1;
    uint32_t nlive = m.nverts, *order = m.oom ? NULL : reorder(&m);
    if (!order) m.oom = 1;
    if (order) decimate(&m, reached > bound ? reached : bound, order, nlive);
    free(order);
    m.decimated = 1;
    if (budget && !m.oom) {
        if (d->progress) d->progress(d->user, 0.9);
        refine(&m, d, bound, e0);
        if (!(heap_top(&m) < out->max_error)) goto done;
        dsp__terrain_free(out);
    }
    if (m.oom || !export(&m, out)) goto fail;
done:
    tin_free(&m);
    if (d->progress) d->progress(d->user, 1.0);
    return DSP_OK;
fail:
    tin_free(&m);
    dsp__terrain_free(out);
    return DSP_ERR_NOMEM;
}

