/* test_mesh.c - SPEC 9 and the bake: subdivision counts (4^L) and exact
 * midpoints; closed meshes (shared and seamed cubes) stay watertight after
 * subdivision and displacement; every written format read back by assimp
 * (an independent reader) with the same counts, positions, normals and uv;
 * simplification within the asked vertical error, checked here against the
 * height map directly; the --base solid is a closed 2-manifold with outward
 * winding; float TIFF and OpenEXR heights match the same data as 16-bit PNG. */
#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <png.h>
#include <stdlib.h>
#include <string.h>
#include <tiffio.h>
#include <unistd.h>

#include "check.h"
#include "mesh/mesh.h"
#include "scenes.h"

static char tmpdir[] = "/tmp/dsp-mesh-XXXXXX";

static const char *tmp(const char *name)
{
    static char buf[8][512];
    static int k;
    k = (k + 1) % 8;
    snprintf(buf[k], sizeof buf[k], "%s/%s", tmpdir, name);
    return buf[k];
}

/* A unit cube: 8 shared vertices (normals along the diagonals), or 24 with a
 * uv seam on every face edge (same positions, per-face uv). */
static dsp_mesh cube(int seamed)
{
    static const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
    dsp_mesh m;
    dsp__mesh_alloc(&m, seamed ? 24 : 8, 12, 1);
    for (int v = 0; v < (seamed ? 24 : 8); v++) {
        int c = seamed ? faces[v / 4][v % 4] : v;
        float p[3] = {(float)(c & 1) - 0.5f, (float)(c >> 1 & 1) - 0.5f, (float)(c >> 2 & 1) - 0.5f};
        memcpy(m.pos + 3 * v, p, sizeof p);
        for (int k = 0; k < 3; k++) m.nrm[3 * v + k] = p[k];
        m.uv[2 * v] = seamed ? (float)(v % 4 == 1 || v % 4 == 2) * 0.5f + 0.1f * (v / 4) : 0.3f * p[0] + 0.5f;
        m.uv[2 * v + 1] = seamed ? (float)(v % 4 >= 2) * 0.5f : 0.3f * p[1] + 0.4f * p[2] + 0.5f;
    }
    for (int f = 0; f < 6; f++) {
        int q[4];
        for (int k = 0; k < 4; k++) q[k] = seamed ? 4 * f + k : faces[f][k];
        uint32_t *t = m.idx + 6 * f;
        t[0] = (uint32_t)q[0]; t[1] = (uint32_t)q[2]; t[2] = (uint32_t)q[1];   /* outward */
        t[3] = (uint32_t)q[0]; t[4] = (uint32_t)q[3]; t[5] = (uint32_t)q[2];
    }
    return m;
}

static void bumpy(int x, int y, int w, int h, float *p)
{
    (void)w; (void)h;
    p[0] = p[1] = p[2] = 0.5f + 0.4f * sinf((float)x * 0.7f) * cosf((float)y * 0.45f);
    p[3] = 1;
}

/* Each undirected edge (by position) must have exactly two faces, and each
 * directed edge exactly one (consistent winding). Returns the bad edges. */
static int manifold_errors(const float *pos, const uint32_t *idx, size_t ntris, size_t nverts)
{
    dsp_mesh m = {.nverts = (uint32_t)nverts, .pos = (float *)pos};
    uint32_t *g = dsp__position_groups(&m);
    size_t ne = ntris * 3;
    uint64_t *dir = malloc(sizeof *dir * ne), *und = malloc(sizeof *und * ne);
    for (size_t t = 0; t < ntris; t++)
        for (int k = 0; k < 3; k++) {
            uint64_t a = g[idx[3 * t + k]], b = g[idx[3 * t + (k + 1) % 3]];
            dir[3 * t + k] = a << 32 | b;
            und[3 * t + k] = a < b ? a << 32 | b : b << 32 | a;
        }
    int cmp(const void *x, const void *y);
    int bad = 0;
    for (int pass = 0; pass < 2; pass++) {
        uint64_t *e = pass ? dir : und;
        qsort(e, ne, sizeof *e, cmp);
        for (size_t i = 0; i < ne;) {
            size_t j = i;
            while (j < ne && e[j] == e[i]) j++;
            if ((pass == 0 && j - i != 2) || (pass == 1 && j - i != 1)) bad++;
            i = j;
        }
    }
    free(dir); free(und); free(g);
    return bad;
}
int cmp(const void *x, const void *y)
{
    uint64_t a = *(const uint64_t *)x, b = *(const uint64_t *)y;
    return (a > b) - (a < b);
}

static double signed_volume(const float *pos, const uint32_t *idx, size_t ntris)
{
    double v = 0;
    for (size_t t = 0; t < ntris; t++) {
        const float *a = pos + 3 * idx[3 * t], *b = pos + 3 * idx[3 * t + 1], *c = pos + 3 * idx[3 * t + 2];
        v += (a[0] * ((double)b[1] * c[2] - (double)b[2] * c[1]) - a[1] * ((double)b[0] * c[2] - (double)b[2] * c[0]) +
              a[2] * ((double)b[0] * c[1] - (double)b[1] * c[0])) / 6.0;
    }
    return v;
}

static void test_subdivision(void)
{
    dsp_image flat = make_image(4, 4, bumpy);
    dsp_mesh tri;
    dsp__mesh_alloc(&tri, 3, 1, 1);
    const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0}, uv[6] = {0, 0, 1, 0, 0, 1};
    memcpy(tri.pos, p, sizeof p);
    memcpy(tri.uv, uv, sizeof uv);
    for (int k = 0; k < 9; k++) tri.nrm[k] = k % 3 == 2;
    tri.idx[0] = 0; tri.idx[1] = 1; tri.idx[2] = 2;
    for (int L = 0; L <= 4; L++) {
        dsp_mesh d;
        CHECK(dsp_mesh_displace(&tri, L, &flat, 0.0f, 0.0f, &d, NULL, 0) == DSP_OK, "level %d", L);
        uint32_t side = 1u << L;
        CHECK(d.ntris == side * side, "level %d: %u triangles, want 4^%d", L, d.ntris, L);
        CHECK(d.nverts == (side + 1) * (side + 2) / 2, "level %d: %u vertices", L, d.nverts);
        if (L == 1) {   /* exact midpoints, uv interpolated alike */
            int found = 0;
            for (uint32_t v = 0; v < d.nverts; v++) {
                const float *q = d.pos + 3 * v, *t = d.uv + 2 * v;
                found += (q[0] == 0.5f && q[1] == 0.0f && t[0] == 0.5f && t[1] == 0.0f) +
                         (q[0] == 0.5f && q[1] == 0.5f && t[0] == 0.5f && t[1] == 0.5f) +
                         (q[0] == 0.0f && q[1] == 0.5f && t[0] == 0.0f && t[1] == 0.5f);
            }
            CHECK(found == 3, "level 1 midpoints found %d of 3", found);
        }
        dsp_mesh_free(&d);
    }
    /* Displacement: one vertex alone, P = P0 + normalize(n) s (h - mid), h wrapped. */
    dsp_mesh d;
    tri.nrm[2] = 2.0f;   /* normalised before use */
    tri.uv[0] = 1.25f;   /* wraps to 0.25 */
    dsp_mesh_displace(&tri, 0, &flat, 0.5f, 0.1f, &d, NULL, 0);
    float texel[4];
    dsp_image *img = &flat;
    float x = 0.25f * 4 - 0.5f, y = 0.0f * 4 - 0.5f;   /* bilinear by hand, wrapping */
    int x0 = (int)floorf(x), y0 = (int)floorf(y);
    float fx = x - x0, fy = y - y0;
    float h = 0;
    for (int j = 0; j < 2; j++)
        for (int i = 0; i < 2; i++) {
            int xi = (x0 + i + 4) % 4, yi = (y0 + j + 4) % 4;
            memcpy(texel, img->rgba + (yi * 4 + xi) * 4, sizeof texel);
            h += (i ? fx : 1 - fx) * (j ? fy : 1 - fy) * (0.2126f * texel[0] + 0.7152f * texel[1] + 0.0722f * texel[2]);
        }
    CHECK_NEAR(d.pos[2], 0.5 * (h - 0.1), 1e-6);
    dsp_mesh_free(&d);
    dsp_mesh_free(&tri);
    CHECK(dsp_mesh_displace(&(dsp_mesh){0}, 9, &flat, 0, 0, &d, NULL, 0) != DSP_OK, "level 9 accepted");
    dsp_image_free(&flat);
}

static void test_watertight(void)
{
    dsp_image img = make_image(16, 16, bumpy);
    for (int seamed = 0; seamed < 2; seamed++) {
        dsp_mesh c = cube(seamed), d;
        CHECK(dsp_mesh_displace(&c, 3, &img, 0.15f, 0.5f, &d, NULL, 0) == DSP_OK, "displace cube");
        CHECK(d.ntris == 12 * 64, "cube triangles %u", d.ntris);
        int bad = manifold_errors(d.pos, d.idx, d.ntris, d.nverts);
        CHECK(bad == 0, "%s cube: %d open or non-manifold edges after displacement", seamed ? "seamed" : "shared", bad);
        CHECK(signed_volume(d.pos, d.idx, d.ntris) > 0.5, "cube volume %g", signed_volume(d.pos, d.idx, d.ntris));
        dsp_mesh_free(&c);
        dsp_mesh_free(&d);
    }
    dsp_image_free(&img);
}

/* Reads a file back with assimp and compares each triangle's corners. */
static void compare_readback(const char *path, const dsp_mesh *m, int has_attrs, int indexed)
{
    const struct aiScene *s = aiImportFile(path, aiProcess_Triangulate);
    CHECK(s && s->mNumMeshes == 1, "%s: assimp cannot read it: %s", path, aiGetErrorString());
    if (!s || s->mNumMeshes != 1) { if (s) aiReleaseImport(s); return; }
    const struct aiMesh *a = s->mMeshes[0];
    CHECK(a->mNumFaces == m->ntris, "%s: %u faces, want %u", path, a->mNumFaces, m->ntris);
    if (indexed) CHECK(a->mNumVertices == m->nverts, "%s: %u vertices, want %u", path, a->mNumVertices, m->nverts);
    int bad = 0, badn = 0, baduv = 0;
    for (unsigned f = 0; f < a->mNumFaces && f < m->ntris; f++)
        for (int k = 0; k < 3; k++) {
            const struct aiVector3D *q = &a->mVertices[a->mFaces[f].mIndices[k]];
            uint32_t v = m->idx[3 * f + k];
            const float *p = m->pos + 3 * v;
            bad += fabsf(q->x - p[0]) > 1e-6f || fabsf(q->y - p[1]) > 1e-6f || fabsf(q->z - p[2]) > 1e-6f;
            if (!has_attrs) continue;
            const struct aiVector3D *nn = &a->mNormals[a->mFaces[f].mIndices[k]];
            badn += fabsf(nn->x - m->nrm[3 * v]) > 1e-5f || fabsf(nn->y - m->nrm[3 * v + 1]) > 1e-5f ||
                    fabsf(nn->z - m->nrm[3 * v + 2]) > 1e-5f;
            if (a->mTextureCoords[0]) {
                const struct aiVector3D *t = &a->mTextureCoords[0][a->mFaces[f].mIndices[k]];
                float want_v = strstr(path, ".glb") ? m->uv[2 * v + 1] : 1.0f - m->uv[2 * v + 1];  /* assimp: GL */
                baduv += fabsf(t->x - m->uv[2 * v]) > 1e-6f || fabsf(t->y - (strstr(path, ".glb") ? 1.0f - want_v : want_v)) > 1e-5f;
            } else {
                baduv++;
            }
        }
    CHECK(bad == 0, "%s: %d corners at other positions", path, bad);
    CHECK(badn == 0, "%s: %d corners with other normals", path, badn);
    CHECK(baduv == 0, "%s: %d corners with other uv", path, baduv);
    aiReleaseImport(s);
}

static void test_formats(void)
{
    dsp_image img = make_image(16, 16, bumpy);
    dsp_mesh c = cube(1), d;
    dsp_mesh_displace(&c, 2, &img, 0.1f, 0.5f, &d, NULL, 0);
    const char *names[4] = {"m.obj", "m.ply", "m.stl", "m.glb"};
    for (int k = 0; k < 4; k++) {
        char err[256];
        CHECK(dsp_mesh_write(tmp(names[k]), &d, err, sizeof err) == DSP_OK, "write %s: %s", names[k], err);
        compare_readback(tmp(names[k]), &d, k != 2, k == 1 || k == 3);
    }
    /* Our own loader reads them back too (welding may merge, counts of triangles stay). */
    dsp_mesh back;
    CHECK(dsp_mesh_load(tmp("m.glb"), &back, NULL, 0) == DSP_OK && back.ntris == d.ntris && back.uv,
          "dsp_mesh_load of our .glb");
    dsp_mesh_free(&back);
    /* OBJ shares positions across uv seams: the seamed cube's 24 vertices
     * are 8 "v" lines, so an importer that welds by index keeps it closed. */
    CHECK(dsp_mesh_write(tmp("seamed.obj"), &c, NULL, 0) == DSP_OK, "write seamed.obj");
    FILE *f = fopen(tmp("seamed.obj"), "r");
    char line[256];
    int nv = 0, nvt = 0, nf = 0;
    while (f && fgets(line, sizeof line, f)) {
        nv += !strncmp(line, "v ", 2);
        nvt += !strncmp(line, "vt ", 3);
        nf += !strncmp(line, "f ", 2);
    }
    if (f) fclose(f);
    CHECK(nv == 8 && nf == 12 && nvt >= 4 && nvt <= 24, "seamed cube as OBJ: %d positions, %d uv, %d faces", nv, nvt, nf);
    const struct aiScene *sc = aiImportFile(tmp("seamed.obj"), aiProcess_JoinIdenticalVertices);
    if (sc && sc->mNumMeshes == 1) {
        const struct aiMesh *a = sc->mMeshes[0];
        float *pos = malloc(sizeof(float) * 3 * a->mNumVertices);
        uint32_t *idx = malloc(sizeof(uint32_t) * 3 * a->mNumFaces);
        for (unsigned v = 0; v < a->mNumVertices; v++) memcpy(pos + 3 * v, &a->mVertices[v], sizeof(float) * 3);
        for (unsigned t = 0; t < a->mNumFaces; t++) memcpy(idx + 3 * t, a->mFaces[t].mIndices, sizeof(uint32_t) * 3);
        CHECK(manifold_errors(pos, idx, a->mNumFaces, a->mNumVertices) == 0, "the seamed cube read back is not closed");
        free(pos); free(idx);
    } else {
        CHECK(0, "seamed.obj unreadable");
    }
    if (sc) aiReleaseImport(sc);
    dsp_mesh_free(&c);
    dsp_mesh_free(&d);
    dsp_image_free(&img);
}

/* The grid bake against positions computed here from SPEC 3. */
static void test_grid_bake(void)
{
    dsp_image img = make_image(40, 30, bumpy);
    dsp_scene s = {.height_map = &img, .grid_x = 21, .grid_y = 13, .strength = 0.3f,
                   .midlevel = 0.2f};
    dsp_image logo = make_image(8, 4, bumpy);   /* aspect 0.5 */
    s.logo = &logo;
    const char *names[4] = {"g.obj", "g.ply", "g.stl", "g.glb"};
    for (int k = 0; k < 4; k++) {
        dsp_bake_stats st;
        char err[256];
        CHECK(dsp_bake_grid(&s, NULL, tmp(names[k]), &st, err, sizeof err) == DSP_OK, "%s: %s", names[k], err);
        CHECK(st.triangles == 2 * 20 * 12 && st.vertices == 21 * 13, "%s: %llu triangles", names[k],
              (unsigned long long)st.triangles);
        const struct aiScene *sc = aiImportFile(tmp(names[k]), aiProcess_Triangulate);
        CHECK(sc && sc->mNumMeshes == 1 && sc->mMeshes[0]->mNumFaces == 480, "%s read back", names[k]);
        if (!sc) continue;
        const struct aiMesh *a = sc->mMeshes[0];
        int bad = 0;
        for (unsigned f = 0; f < a->mNumFaces; f++)
            for (int c = 0; c < 3; c++) {
                const struct aiVector3D *q = &a->mVertices[a->mFaces[f].mIndices[c]];
                /* grid indices from x, y; z from the map by SPEC 3 (double) */
                double u = (q->x + 1) / 2, v = (0.5 - q->y) / 1.0;
                double gx = u * 39, gy = v * 29;
                int x0 = (int)floor(gx), y0 = (int)floor(gy);
                if (x0 > 38) x0 = 38;
                if (y0 > 28) y0 = 28;
                double fx = gx - x0, fy = gy - y0, h = 0;
                for (int j = 0; j < 2; j++)
                    for (int i = 0; i < 2; i++) {
                        const float *t = img.rgba + ((y0 + j) * 40 + x0 + i) * 4;
                        h += (i ? fx : 1 - fx) * (j ? fy : 1 - fy) * (0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2]);
                    }
                bad += fabs(q->z - 0.3 * (h - 0.2)) > 2e-6;
            }
        CHECK(bad == 0, "%s: %d corners off the SPEC 3 surface", names[k], bad);
        aiReleaseImport(sc);
    }
    /* The solid: closed, outward. */
    dsp_bake_desc b = {.base = 0.2f};
    CHECK(dsp_bake_grid(&s, &b, tmp("solid.ply"), NULL, NULL, 0) == DSP_OK, "bake solid");
    const struct aiScene *sc = aiImportFile(tmp("solid.ply"), aiProcess_Triangulate);
    if (sc && sc->mNumMeshes == 1) {
        const struct aiMesh *a = sc->mMeshes[0];
        float *pos = malloc(sizeof(float) * 3 * a->mNumVertices);
        uint32_t *idx = malloc(sizeof(uint32_t) * 3 * a->mNumFaces);
        for (unsigned v = 0; v < a->mNumVertices; v++) {
            pos[3 * v] = a->mVertices[v].x; pos[3 * v + 1] = a->mVertices[v].y; pos[3 * v + 2] = a->mVertices[v].z;
        }
        float zmin = 1e9f;
        for (unsigned f = 0; f < a->mNumFaces; f++)
            for (int c = 0; c < 3; c++) idx[3 * f + c] = a->mFaces[f].mIndices[c];
        for (unsigned v = 0; v < a->mNumVertices; v++) zmin = fminf(zmin, pos[3 * v + 2]);
        CHECK(manifold_errors(pos, idx, a->mNumFaces, a->mNumVertices) == 0, "solid is not a closed 2-manifold");
        CHECK(signed_volume(pos, idx, a->mNumFaces) > 0.0, "solid winding points inwards");
        /* the bottom sits base below the lowest top point */
        float top_min = 1e9f;
        for (unsigned v = 0; v < 21 * 13; v++) top_min = fminf(top_min, pos[3 * v + 2]);
        CHECK_NEAR(zmin, top_min - 0.2f, 1e-6);
        free(pos); free(idx);
    } else {
        CHECK(0, "solid.ply not readable");
    }
    if (sc) aiReleaseImport(sc);
    dsp_image_free(&img);
    dsp_image_free(&logo);
}

/* Simplification: the max vertical error of the written mesh, measured here
 * against the map, is within the bound (in height units). */
static void test_simplify(void)
{
    dsp_image img = make_image(64, 64, bumpy);
    for (int i = 0; i < 64 * 64; i++)    /* smoother: most of the area is simplifiable */
        img.rgba[i * 4] = img.rgba[i * 4 + 1] = img.rgba[i * 4 + 2] =
            0.5f + 0.3f * sinf((float)(i % 64) * 0.08f) * cosf((float)(i / 64) * 0.05f);
    dsp_scene s = {.height_map = &img, .strength = 0.4f};
    const float bounds[3] = {0.002f, 0.01f, 0.05f};
    for (int k = 0; k < 3; k++) {
        dsp_bake_desc b = {.max_error = bounds[k]};
        dsp_bake_stats st;
        CHECK(dsp_bake_grid(&s, &b, tmp("s.ply"), &st, NULL, 0) == DSP_OK, "simplify");
        CHECK(st.simplified && st.triangles < 2 * 63 * 63, "bound %g: %llu triangles, not simplified", bounds[k],
              (unsigned long long)st.triangles);
        const struct aiScene *sc = aiImportFile(tmp("s.ply"), 0);
        if (!sc) { CHECK(0, "read back"); continue; }
        const struct aiMesh *a = sc->mMeshes[0];
        double worst = 0;
        for (int gy = 0; gy < 64; gy++)
            for (int gx = 0; gx < 64; gx++) {
                double px = 2.0 * gx / 63 - 1, py = 1 - 2.0 * gy / 63;
                const float *t = img.rgba + (gy * 64 + gx) * 4;
                double hz = 0.4 * (0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2]), best = 1e9;
                for (unsigned f = 0; f < a->mNumFaces; f++) {
                    const struct aiVector3D *v0 = &a->mVertices[a->mFaces[f].mIndices[0]];
                    const struct aiVector3D *v1 = &a->mVertices[a->mFaces[f].mIndices[1]];
                    const struct aiVector3D *v2 = &a->mVertices[a->mFaces[f].mIndices[2]];
                    double d = (v1->y - v2->y) * (v0->x - v2->x) + (v2->x - v1->x) * (v0->y - v2->y);
                    if (d == 0) continue;
                    double l0 = ((v1->y - v2->y) * (px - v2->x) + (v2->x - v1->x) * (py - v2->y)) / d;
                    double l1 = ((v2->y - v0->y) * (px - v2->x) + (v0->x - v2->x) * (py - v2->y)) / d, l2 = 1 - l0 - l1;
                    if (l0 < -1e-5 || l1 < -1e-5 || l2 < -1e-5) continue;   /* float positions */
                    double e = fabs(l0 * v0->z + l1 * v1->z + l2 * v2->z - hz) / 0.4;
                    if (e < best) best = e;
                }
                if (best > worst) worst = best;
            }
        CHECK(worst <= bounds[k] + 1e-6, "bound %g: measured %g here (%g by the baker)", bounds[k], worst, st.max_error);
        aiReleaseImport(sc);
    }
    dsp_image_free(&img);
}

/* ---- float height maps ---- */

static float sample_value(int x, int y) { return 120.0f + 900.0f * (float)((x * 7 + y * 3) % 50) / 49.0f; }

static void test_float_maps(void)
{
    enum { W = 37, H = 23 };
    float data[W * H];
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) data[y * W + x] = sample_value(x, y);
    /* float TIFF through libtiff */
    TIFF *t = TIFFOpen(tmp("h.tif"), "w");
    TIFFSetField(t, TIFFTAG_IMAGEWIDTH, W); TIFFSetField(t, TIFFTAG_IMAGELENGTH, H);
    TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, 32); TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, 1);
    TIFFSetField(t, TIFFTAG_SAMPLEFORMAT, SAMPLEFORMAT_IEEEFP); TIFFSetField(t, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
    TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, 4);
    for (int y = 0; y < H; y++) TIFFWriteScanline(t, data + y * W, (uint32_t)y, 0);
    TIFFClose(t);
    /* the same floats in 16x16 tiles, the last column and row of tiles
     * partly outside the 37x23 image */
    t = TIFFOpen(tmp("tiled.tif"), "w");
    TIFFSetField(t, TIFFTAG_IMAGEWIDTH, W); TIFFSetField(t, TIFFTAG_IMAGELENGTH, H);
    TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, 32); TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, 1);
    TIFFSetField(t, TIFFTAG_SAMPLEFORMAT, SAMPLEFORMAT_IEEEFP); TIFFSetField(t, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
    TIFFSetField(t, TIFFTAG_TILEWIDTH, 16); TIFFSetField(t, TIFFTAG_TILELENGTH, 16);
    for (int ty = 0; ty < H; ty += 16)
        for (int tx = 0; tx < W; tx += 16) {
            float tile[16 * 16] = {0};
            for (int y = 0; y < 16 && ty + y < H; y++)
                for (int x = 0; x < 16 && tx + x < W; x++) tile[y * 16 + x] = data[(ty + y) * W + tx + x];
            TIFFWriteTile(t, tile, (uint32_t)tx, (uint32_t)ty, 0, 0);
        }
    TIFFClose(t);
    /* the same as 16-bit PNG, mapped min..max to 0..65535 */
    FILE *f = fopen(tmp("h.png"), "wb");
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(png);
    png_init_io(png, f);
    png_set_IHDR(png, info, W, H, 16, PNG_COLOR_TYPE_GRAY, 0, 0, 0);
    png_write_info(png, info);
    for (int y = 0; y < H; y++) {
        unsigned char row[2 * W];
        for (int x = 0; x < W; x++) {
            unsigned v = (unsigned)lround((data[y * W + x] - 120.0) / 900.0 * 65535);
            row[2 * x] = (unsigned char)(v >> 8); row[2 * x + 1] = (unsigned char)v;
        }
        png_write_row(png, row);
    }
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    fclose(f);
    /* raw floats for ffmpeg's EXR encoder (an independent writer) */
    f = fopen(tmp("h.raw"), "wb");
    fwrite(data, sizeof data, 1, f);
    fclose(f);
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "ffmpeg -v error -y -f rawvideo -pix_fmt grayf32le -s %dx%d -i %s -c:v exr "
             "-compression 0 %s", W, H, tmp("h.raw"), tmp("h.exr"));
    int have_exr = system(cmd) == 0;
    CHECK(have_exr, "ffmpeg cannot write the EXR test file (ffmpeg with its EXR encoder is required)");

    dsp_image ref, tif, exr;
    CHECK(dsp_image_load(tmp("h.png"), &ref, NULL, 0) == DSP_OK, "png");
    char err[256];
    CHECK(dsp_image_load(tmp("h.tif"), &tif, err, sizeof err) == DSP_OK, "float tiff: %s", err);
    CHECK(tif.float_samples, "TIFF float not flagged");
    CHECK_NEAR(tif.rgba[0], data[0], 1e-3);                       /* kept as they are */
    dsp_image_normalize(&tif, NULL);
    int bad = 0;
    for (int i = 0; i < W * H; i++) bad += fabsf(tif.rgba[i * 4] - ref.rgba[i * 4]) > 1.0f / 65535 + 1e-6f;
    CHECK(bad == 0, "%d TIFF samples differ from the 16-bit PNG", bad);
    dsp_image tiled;
    CHECK(dsp_image_load(tmp("tiled.tif"), &tiled, err, sizeof err) == DSP_OK, "tiled float tiff: %s", err);
    if (tiled.rgba) {
        bad = 0;
        for (int i = 0; i < W * H; i++) bad += tiled.rgba[i * 4] != data[i];
        CHECK(bad == 0 && tiled.width == W && tiled.height == H, "%d tiled TIFF samples differ from the floats written",
              bad);
    }
    dsp_image_free(&tiled);
    if (have_exr) {
        CHECK(dsp_image_load(tmp("h.exr"), &exr, err, sizeof err) == DSP_OK, "exr: %s", err);
        if (exr.rgba) {
            CHECK_NEAR(exr.rgba[(5 * W + 3) * 4], data[5 * W + 3], 1e-3);
            float range[2] = {120.0f, 1020.0f};
            dsp_image_normalize(&exr, range);
            bad = 0;
            for (int i = 0; i < W * H; i++) bad += fabsf(exr.rgba[i * 4] - ref.rgba[i * 4]) > 1.0f / 65535 + 1e-6f;
            CHECK(bad == 0, "%d EXR samples differ from the 16-bit PNG", bad);
        }
        dsp_image_free(&exr);
    }
    dsp_image_free(&ref);
    dsp_image_free(&tif);
}

int main(void)
{
    if (!mkdtemp(tmpdir)) return 1;
    test_subdivision();
    test_watertight();
    test_formats();
    test_grid_bake();
    test_simplify();
    test_float_maps();
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
    if (system(cmd) != 0) return 1;
    return check_report("test_mesh");
}
