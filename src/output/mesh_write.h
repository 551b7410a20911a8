/* mesh_write.h - mesh writers reading from a source of vertices and
 * triangles, so an in-memory mesh and a procedural grid too big for memory
 * (streamed row by row) go through the same code. */
#ifndef DSP_MESH_WRITE_H
#define DSP_MESH_WRITE_H

#include <stdint.h>

#include "core/error.h"

typedef struct dsp__mesh_src {
    uint64_t nverts, ntris;
    int has_uv;
    void *ctx;
    /* Vertex k; nrm and uv may be NULL when not wanted. Called in order of
     * k in each pass, and at random for STL. */
    void (*vertex)(void *ctx, uint64_t k, float pos[3], float nrm[3], float uv[2]);
    void (*triangle)(void *ctx, uint64_t t, uint32_t idx[3]);
    /* optional: told the share written so far, every 64 Ki items */
    void (*progress)(void *user, double fraction);
    void *user;
    /* OBJ: one v, vn and vt line per distinct value, faces indexing each
     * on its own (a mesh in memory, whose uv seams and hard edges repeat
     * positions); streamed grids never repeat one and leave this 0. */
    int share_obj;
    /* Where the positions are offsets from (georeferenced bakes: a CRS's
     * metres, too large for float32): OBJ writes origin + p in double, PLY
     * as double properties, .glb as the node's translation, STL (float32
     * only) adds it in float (the bake refuses STL for CRS positions). All
     * zero: the positions as they are. */
    double origin[3];
} dsp__mesh_src;

/* Calls src->progress for item k of a pass that is `pass` of `passes`. */
static inline void dsp__mesh_progress(const dsp__mesh_src *s, uint64_t k, uint64_t n, int pass, int passes)
{
    if (s->progress && (k & 0xffff) == 0 && n)
        s->progress(s->user, ((double)pass + (double)k / (double)n) / (double)passes);
}

/* Writes OBJ, binary PLY, binary STL or .glb by the extension of path,
 * atomically. */
dsp_result dsp__write_mesh_src(const char *path, const dsp__mesh_src *src, char *err, size_t n);

/* The format of a mesh output name: 0 when not one we write. */
int dsp__mesh_format(const char *path);

#endif
