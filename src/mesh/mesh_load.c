/* mesh_load.c - dsp_mesh_load(): OBJ, PLY and glTF through assimp's C API.
 * assimp triangulates, applies node transforms, welds identical vertices and
 * flips v to our convention (v downwards); this file merges the scene's
 * meshes into one indexed mesh and checks the counts. */
#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "core/dynlib.h"
#include "core/file.h"
#include "core/limits.h"
#include "mesh/mesh.h"

#define ASSIMP_FUNCS(X) X(aiImportFileEx) X(aiGetErrorString) X(aiReleaseImport)
DSP__DYNLIB(assimp, DSP_SONAME_ASSIMP, ASSIMP_FUNCS)

void dsp_mesh_free(dsp_mesh *m)
{
    if (!m) return;
    free(m->pos); free(m->nrm); free(m->uv); free(m->idx);
    memset(m, 0, sizeof *m);
}

int dsp__mesh_alloc(dsp_mesh *m, uint64_t nverts, uint64_t ntris, int with_uv)
{
    memset(m, 0, sizeof *m);
    if (nverts > 0xffffffffu || ntris > DSP_MAX_MESH_TRIANGLES * 4ull) return 0;
    if (!dsp__fits_memory(nverts * (with_uv ? 32 : 24) + ntris * 12)) return 0;
    m->pos = malloc(sizeof(float) * 3 * (nverts ? nverts : 1));
    m->nrm = malloc(sizeof(float) * 3 * (nverts ? nverts : 1));
    m->uv = with_uv ? malloc(sizeof(float) * 2 * (nverts ? nverts : 1)) : NULL;
    m->idx = malloc(sizeof(uint32_t) * 3 * (ntris ? ntris : 1));
    if (!m->pos || !m->nrm || (with_uv && !m->uv) || !m->idx) { dsp_mesh_free(m); return 0; }
    m->nverts = (uint32_t)nverts;
    m->ntris = (uint32_t)ntris;
    return 1;
}

/* Not aiProcess_Triangulate nor JoinIdenticalVertices: assimp 5.2 aborts or
 * crashes in them on malformed files (found by fuzzing). Polygons are split
 * into fans below, faces of fewer than 3 corners (points, lines) skipped,
 * and identical vertices welded by dsp__mesh_weld. */
static const unsigned import_flags = aiProcess_PreTransformVertices | aiProcess_FlipUVs;

static dsp_result from_scene(const struct aiScene *sc, const char *path, dsp_mesh *out, char *err, size_t n);

/* The formats we read, by name: assimp has some forty readers and picks one
 * by content when the name does not say, so everything else is refused
 * before it sees the file (several of those readers crash or never end on
 * small malformed files). Then the checks of the formats whose readers trust
 * their input (glTF, PLY; OBJ's reader is fuzzed as it is). */
static int known(const char *ext)
{
    return ext && (!strcasecmp(ext, "obj") || !strcasecmp(ext, "ply") || !strcasecmp(ext, "gltf") ||
                   !strcasecmp(ext, "glb"));
}

static dsp_result precheck(const char *ext, const unsigned char *d, size_t size, const char *dir, const char *name,
                           char *err, size_t n)
{
    if (!known(ext))
        return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: not a mesh displace reads (.obj, .ply, .gltf or .glb)", name);
    if (!strcasecmp(ext, "gltf") || !strcasecmp(ext, "glb")) return dsp__gltf_check(d, size, dir, name, err, n);
    if (!strcasecmp(ext, "ply")) return dsp__ply_check(d, size, name, err, n);
    return DSP_OK;
}

/* assimp reads file through io; name is for the messages. */
static dsp_result import(const char *file, dsp__mesh_io *io, const char *name, dsp_mesh *out, char *err, size_t n)
{
    const struct aiScene *sc = assimp.aiImportFileEx(file, import_flags, &io->io);
    if (sc) return from_scene(sc, name, out, err, n);
    const char *why = assimp.aiGetErrorString();
    if (strstr(why, "bad_alloc"))   /* an allocation of assimp's over the budget (C++ new) */
        return dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", name);
    return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: cannot read as a mesh: %s", name, why);
}

dsp_result dsp_mesh_load(const char *path, dsp_mesh *out, char *err, size_t n)
{
    memset(out, 0, sizeof *out);
    const char *slash = strrchr(path, '/'), *dot = strrchr(slash ? slash : path, '.');
    if (!known(dot ? dot + 1 : NULL)) return precheck(NULL, NULL, 0, NULL, path, err, n);
    unsigned char *buf;
    size_t size;
    dsp_result r = dsp__read_input(path, DSP__MAX_MESH_FILE_BYTES, &buf, &size, err, n);
    if (r != DSP_OK) return r;
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", path);
    char *end = strrchr(dir, '/');
    if (end) *end = 0; else snprintf(dir, sizeof dir, ".");
    r = size ? precheck(dot + 1, buf, size, dir, path, err, n) : dsp__fail(err, n, DSP_ERR_FORMAT, "%s: empty", path);
    free(buf);
    if (r != DSP_OK) return r;
    /* by path: a .gltf names its buffers relative to it (checked above) */
    if (!dsp__dynlib_open(&assimp_lib, path, "reading meshes", err, n)) return DSP_ERR_UNSUPPORTED;
    dsp__mesh_io io;
    dsp__mesh_io_init(&io, NULL, 0, NULL);
    return import(path, &io, path, out, err, n);
}

dsp_result dsp_mesh_load_memory(const void *data, size_t size, const char *hint, const char *name, dsp_mesh *out,
                                char *err, size_t n)
{
    memset(out, 0, sizeof *out);
    if (size == 0 || size > 0x7fffffffu) return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: empty or too large", name);
    dsp_result pr = precheck(hint, data, size, NULL, name, err, n);
    if (pr != DSP_OK) return pr;
    if (!dsp__dynlib_open(&assimp_lib, name, "reading meshes", err, n)) return DSP_ERR_UNSUPPORTED;
    char file[32];                 /* the one file there is, named so assimp picks the hint's reader */
    snprintf(file, sizeof file, "$memory$.%.8s", hint);
    dsp__mesh_io io;
    dsp__mesh_io_init(&io, data, size, file);
    return import(file, &io, name, out, err, n);
}

/* Merges the scene's triangle meshes into one; releases the scene. */
static dsp_result from_scene(const struct aiScene *sc, const char *path, dsp_mesh *out, char *err, size_t n)
{
    uint64_t nv = 0, nt = 0;
    int all_uv = 1, all_normals = 1;
    for (unsigned i = 0; i < sc->mNumMeshes; i++) {
        const struct aiMesh *m = sc->mMeshes[i];
        nv += m->mNumVertices;
        for (unsigned k = 0; k < m->mNumFaces; k++)
            nt += m->mFaces[k].mNumIndices >= 3 ? m->mFaces[k].mNumIndices - 2 : 0;
        all_uv &= m->mTextureCoords[0] != NULL;
        all_normals &= m->mNormals != NULL;
    }
    if (nt == 0) {
        assimp.aiReleaseImport(sc);
        return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: no triangles", path);
    }
    if (nt > DSP_MAX_MESH_TRIANGLES || nv > DSP_MAX_MESH_TRIANGLES * 3ull) {
        assimp.aiReleaseImport(sc);
        return dsp__fail(err, n, DSP_ERR_TOO_LARGE, "%s: %llu triangles, above the limit of %u", path,
                         (unsigned long long)nt, DSP_MAX_MESH_TRIANGLES);
    }
    if (!dsp__mesh_alloc(out, nv, nt, all_uv)) {
        assimp.aiReleaseImport(sc);
        return dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", path);
    }
    uint32_t base = 0, t = 0;
    for (unsigned i = 0; i < sc->mNumMeshes; i++) {
        const struct aiMesh *m = sc->mMeshes[i];
        for (unsigned v = 0; v < m->mNumVertices; v++) {
            float *p = out->pos + 3 * (size_t)(base + v), *q = out->nrm + 3 * (size_t)(base + v);
            p[0] = m->mVertices[v].x; p[1] = m->mVertices[v].y; p[2] = m->mVertices[v].z;
            if (m->mNormals) { q[0] = m->mNormals[v].x; q[1] = m->mNormals[v].y; q[2] = m->mNormals[v].z; }
            if (out->uv) {
                out->uv[2 * (size_t)(base + v)] = m->mTextureCoords[0][v].x;
                out->uv[2 * (size_t)(base + v) + 1] = m->mTextureCoords[0][v].y;
            }
        }
        for (unsigned k = 0; k < m->mNumFaces; k++) {
            const struct aiFace *fc = &m->mFaces[k];
            for (unsigned c = 0; c < fc->mNumIndices; c++)
                if (fc->mIndices[c] >= m->mNumVertices) {
                    assimp.aiReleaseImport(sc);
                    dsp_mesh_free(out);
                    return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: a face names a missing vertex", path);
                }
            for (unsigned c = 2; c < fc->mNumIndices; c++) {   /* a fan: (0, c-1, c) */
                out->idx[3 * (size_t)t] = base + fc->mIndices[0];
                out->idx[3 * (size_t)t + 1] = base + fc->mIndices[c - 1];
                out->idx[3 * (size_t)t + 2] = base + fc->mIndices[c];
                t++;
            }
        }
        base += m->mNumVertices;
    }
    assimp.aiReleaseImport(sc);
    for (size_t i = 0; i < 3 * (size_t)out->nverts; i++)
        if (!isfinite(out->pos[i]) || (out->uv && i < 2 * (size_t)out->nverts && !isfinite(out->uv[i]))) {
            dsp_mesh_free(out);
            return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: a position or uv is not finite", path);
        }
    if (!all_normals) dsp__mesh_normals(out);
    if (!dsp__mesh_weld(out)) {
        dsp_mesh_free(out);
        return dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", path);
    }
    return DSP_OK;
}
