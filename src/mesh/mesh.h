/* mesh.h - internals shared by the mesh files: allocation, position groups
 * (vertices at exactly the same position), area-weighted normals. */
#ifndef DSP_MESH_H
#define DSP_MESH_H

#include <math.h>
#include <stdio.h>

#include <assimp/cfileio.h>

#include "core/error.h"

/* The largest mesh file read, and the most all of a glTF's buffers may hold
 * together. */
#define DSP__MAX_MESH_FILE_BYTES (1ull << 30)

/* The file system handed to assimp (mesh_io.c): every file it opens passes
 * dsp__open_input and the size limits; with memory_name set, that one
 * buffer is the only file there is. */
typedef struct dsp__mesh_io {
    struct aiFileIO io;
    const void *memory;
    size_t memory_size;
    const char *memory_name;
} dsp__mesh_io;
void dsp__mesh_io_init(dsp__mesh_io *m, const void *memory, size_t size, const char *memory_name);

/* Allocates nverts / ntris (uv when with_uv); 0 when too big or no memory. */
int dsp__mesh_alloc(dsp_mesh *m, uint64_t nverts, uint64_t ntris, int with_uv);

/* glTF / GLB structure checks before assimp reads it (gltf_check.c); dir is
 * the folder for external buffers, NULL to refuse them. */
dsp_result dsp__gltf_check(const unsigned char *data, size_t size, const char *dir, const char *name,
                           char *err, size_t err_size);

/* PLY header and body checks before assimp reads it (ply_check.c). */
dsp_result dsp__ply_check(const unsigned char *data, size_t size, const char *name, char *err, size_t err_size);

/* Merges vertices equal in position, normal and uv (bit for bit) and
 * renumbers the triangles; 0 when out of memory. */
int dsp__mesh_weld(dsp_mesh *m);

/* group[v] = the lowest-numbered vertex at the same position as v. NULL
 * when out of memory. */
uint32_t *dsp__position_groups(const dsp_mesh *m);

/* Normals as the normalised, area-weighted sums of the adjacent face
 * normals, summed over position groups (so seams shade alike). Returns 0 when
 * out of memory. */
int dsp__mesh_normals(dsp_mesh *m);

#endif
