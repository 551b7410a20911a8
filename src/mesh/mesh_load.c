/* mesh_load.c - dsp_mesh_load(): OBJ, PLY and glTF through assimp's C API.
 * assimp triangulates, applies node transforms, welds identical vertices and
 * flips v to our convention (v downwards); this file merges the scene's
 * meshes into one indexed mesh and checks the counts. */
#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <stdlib.h>
#include <string.h>

#include "mesh/mesh.h"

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
    m->pos = malloc(sizeof(float) * 3 * (nverts ? nverts : 1));
    m->nrm = malloc(sizeof(float) * 3 * (nverts ? nverts : 1));
    m->uv = with_uv ? malloc(sizeof(float) * 2 * (nverts ? nverts : 1)) : NULL;
    m->idx = malloc(sizeof(uint32_t) * 3 * (ntris ? ntris : 1));
    if (!m->pos || !m->nrm || (with_uv && !m->uv) || !m->idx) { dsp_mesh_free(m); return 0; }
    m->nverts = (uint32_t)nverts;
    m->ntris = (uint32_t)ntris;
    return 1;
}

dsp_result dsp_mesh_load(const char *path, dsp_mesh *out, char *err, size_t n)
{
    memset(out, 0, sizeof *out);
    FILE *f = fopen(path, "rb");
    if (!f) return dsp__fail(err, n, DSP_ERR_IO, "%s: cannot open", path);
    fclose(f);
    unsigned flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices |
                     aiProcess_FlipUVs | aiProcess_SortByPType | aiProcess_FindDegenerates;
    const struct aiScene *sc = aiImportFile(path, flags);
    if (!sc) return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: cannot read as a mesh: %s", path, aiGetErrorString());
    uint64_t nv = 0, nt = 0;
    int all_uv = 1, all_normals = 1;
    for (unsigned i = 0; i < sc->mNumMeshes; i++) {
        const struct aiMesh *m = sc->mMeshes[i];
        if (!(m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
        nv += m->mNumVertices;
        for (unsigned k = 0; k < m->mNumFaces; k++) nt += m->mFaces[k].mNumIndices == 3;
        all_uv &= m->mTextureCoords[0] != NULL;
        all_normals &= m->mNormals != NULL;
    }
    if (nt == 0) {
        aiReleaseImport(sc);
        return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: no triangles", path);
    }
    if (nt > DSP_MAX_MESH_TRIANGLES || nv > DSP_MAX_MESH_TRIANGLES * 3ull) {
        aiReleaseImport(sc);
        return dsp__fail(err, n, DSP_ERR_TOO_LARGE, "%s: %llu triangles, above the limit of %u", path,
                         (unsigned long long)nt, DSP_MAX_MESH_TRIANGLES);
    }
    if (!dsp__mesh_alloc(out, nv, nt, all_uv)) {
        aiReleaseImport(sc);
        return dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", path);
    }
    uint32_t base = 0, t = 0;
    for (unsigned i = 0; i < sc->mNumMeshes; i++) {
        const struct aiMesh *m = sc->mMeshes[i];
        if (!(m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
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
            if (fc->mNumIndices != 3) continue;
            for (int c = 0; c < 3; c++) out->idx[3 * (size_t)t + c] = base + fc->mIndices[c];
            t++;
        }
        base += m->mNumVertices;
    }
    aiReleaseImport(sc);
    for (size_t i = 0; i < 3 * (size_t)out->nverts; i++)
        if (!isfinite(out->pos[i]) || (out->uv && i < 2 * (size_t)out->nverts && !isfinite(out->uv[i]))) {
            dsp_mesh_free(out);
            return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: a position or uv is not finite", path);
        }
    if (!all_normals) dsp__mesh_normals(out);
    return DSP_OK;
}
