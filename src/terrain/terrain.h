/* terrain.h - height-field triangulation: a lean triangle mesh over a grid
 * of heights whose vertical error is bounded at every grid vertex.
 *
 * What it does: greedy insertion into a Delaunay triangulation (Garland and
 * Heckbert 1995: every triangle keeps its worst grid point as a candidate, a
 * heap picks the worst triangle, its candidate is inserted, and only the
 * triangles the insertion changed are scanned again), then decimation: every
 * vertex whose removal keeps the bound is removed (each tried once), its
 * hole retriangulated by the first triangulation found within the bound (a
 * data-dependent triangulation, no longer Delaunay). With a triangle or vertex budget the
 * two alternate: insert up to the budget, remove at the error reached, insert
 * again, so the same budget ends at a lower error. Large grids with a bound
 * are done as two halves at once (terrain.c); the algorithm is tin.c.
 *
 * What it does not do: read images or write files (bake/bake.c does), or
 * place vertices off the grid: every vertex is a grid point and keeps its
 * height, so the error is zero at the vertices.
 *
 * Error: max |plane - height| over the grid points each triangle covers
 * (closed triangles), in the units of the heights given. */
#ifndef DSP_TERRAIN_H
#define DSP_TERRAIN_H

#include <stddef.h>
#include <stdint.h>

#include "core/error.h"
#include "core/heights.h"

/* Sides up to 2^14 + 1 points: the in-circle determinant of integer points
 * then stays below 2^61 (differences < 2^14, squared sums < 2^29, each
 * product of three < 2^58, three of them summed) and fits int64. */
#define DSP__TERRAIN_MAX_SIDE 16385

typedef struct dsp__terrain_desc {
    dsp__heights h;          /* point (x, y) at dsp__height_at(&h, x, y): floats or 16-bit samples */
    int nx, ny;              /* points per row and column, at least 2 */
    double max_error;        /* > 0: stop once every point is within it */
    uint64_t max_triangles;  /* > 0: at most this many triangles */
    uint64_t max_vertices;   /* > 0: at most this many vertices */
    /* Tiles: the four borders are simplified first as polylines of their
     * own, to max_error, and kept: two tiles that share a border share its
     * vertices exactly. Needs max_error. */
    int lock_border;
    /* Insertion only, no decimation: the result stays a Delaunay
     * triangulation of its vertices (better-shaped, more triangles). */
    int delaunay;
    void (*progress)(void *user, double fraction);   /* optional */
    void *user;
} dsp__terrain_desc;

typedef struct dsp__terrain {
    uint32_t nverts, ntris;
    uint32_t *xy;            /* vertex k at grid point (xy[2k], xy[2k + 1]) */
    uint32_t *idx;           /* 3 a triangle, clockwise in (x right, y down): counter-clockwise
                                seen from +z once y points up, as in SPEC 3 */
    double max_error;        /* the worst error of the result: every triangle's own, from a
                                scan of all its points (exact but for float rounding) */
} dsp__terrain;

dsp_result dsp__terrain_build(const dsp__terrain_desc *d, dsp__terrain *out, char *err, size_t n);
void dsp__terrain_free(dsp__terrain *t);

#endif
