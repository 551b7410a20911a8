/* grid.c - the displacement stage of SPEC 3: the quad's vertex grid, heights
 * read bilinearly (corner-aligned) from the height map's luma, positions moved
 * along +z, normals by central differences of the displaced grid. Runs by
 * rows so the renderer can split it over threads; it does not project or
 * shade anything (and a mesh instead of the quad is surface.c's). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/heights.h"
#include "pipeline.h"

int dsp__grid_reserve(dsp__surface *g, int nx, int ny)
{
    if (g->nx == nx && g->ny == ny) return 1;
    dsp__surface_free(g);
    size_t n = (size_t)nx * ny, ntris = (size_t)(nx - 1) * (ny - 1) * 2;
    int ok = 1;
    for (int k = 0; k < 3; k++) {
        ok &= (g->pos[k] = malloc(n * sizeof(float))) != NULL;
        ok &= (g->nrm[k] = malloc(n * sizeof(float))) != NULL;
    }
    ok &= (g->uv = malloc(n * 2 * sizeof(float))) != NULL;
    ok &= (g->h = malloc(n * sizeof(float))) != NULL;
    ok &= (g->idx = malloc(ntris * 3 * sizeof(uint32_t))) != NULL;
    if (!ok) { dsp__surface_free(g); return 0; }
    g->nx = nx; g->ny = ny; g->nverts = (int)n; g->ntris = (uint32_t)ntris;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            g->uv[2 * (j * nx + i)] = (float)i / (float)(nx - 1);
            g->uv[2 * (j * nx + i) + 1] = (float)j / (float)(ny - 1);
        }
    /* Cell (i, j): (i,j) (i,j+1) (i+1,j) and (i+1,j) (i,j+1) (i+1,j+1). */
    uint32_t *t = g->idx;
    for (int j = 0; j + 1 < ny; j++)
        for (int i = 0; i + 1 < nx; i++) {
            uint32_t a = (uint32_t)(j * nx + i), b = a + (uint32_t)nx;
            t[0] = a; t[1] = b; t[2] = a + 1;
            t[3] = a + 1; t[4] = b; t[5] = b + 1;
            t += 6;
        }
    g->height_key = 0;
    g->mesh_key = 0;
    g->uv_version++;
    return 1;
}

/* Texel (x, y) of a height map: RGBA, whose luma is the height, or the
 * luma alone (dsp_image_to_height: the same floats, computed once), or
 * its 16-bit samples (core/heights.h). */
static inline float height_texel(const dsp_image *img, int y, int x)
{
    size_t k = (size_t)y * img->width + (size_t)x;
    return img->channels == 1 ? dsp__height_value(img, k) : dsp__luma(img->rgba + 4 * k);
}

/* Vertex k of `steps` + 1 along one axis of n texels: texel coordinate
 * x = k (n - 1) / steps (SPEC 3), as the two texels either side and the
 * weight of the second. The division is done on integers, exactly: a vertex
 * that falls on a texel (every one when the grid is the map's size, and
 * wherever k (n - 1) is a multiple of steps) gets weight 0 and so that
 * texel's height bit for bit (h0 + (h1 - h0) 0 = h0), whatever n is; a float
 * k / steps * (n - 1) is off by an ulp for most sizes (777, 1201, 3601,
 * 10000 ...) and blended two texels. Only the weight is rounded. */
static inline void texel_pair(int k, int steps, int n, int *i0, int *i1, float *f)
{
    int64_t num = (int64_t)k * (n - 1);
    int a = (int)(num / steps);
    *i0 = a;
    *i1 = a + 1 < n ? a + 1 : a;
    *f = (float)(num - (int64_t)a * steps) / (float)steps;
}

/* h(i, j): bilinear on the luma at texel (i (W-1) / (nx-1), j (H-1) / (ny-1)). */
static float height_at(const dsp_image *img, int i, int nx, int j, int ny)
{
    int x0, x1, y0, y1;
    float fx, fy;
    texel_pair(i, nx - 1, img->width, &x0, &x1, &fx);
    texel_pair(j, ny - 1, img->height, &y0, &y1, &fy);
    float top = height_texel(img, y0, x0) + (height_texel(img, y0, x1) - height_texel(img, y0, x0)) * fx;
    float bot = height_texel(img, y1, x0) + (height_texel(img, y1, x1) - height_texel(img, y1, x0)) * fx;
    return top + (bot - top) * fy;
}

void dsp__grid_height_row(const dsp_image *height, int nx, int ny, int j, int i0, int i1, float *h)
{
    enum { CHUNK = 256, SPAN = 2 * CHUNK + 8 };
    if (height->width - 1 > 2 * (nx - 1)) {    /* a map over twice as fine: each point on its own */
        for (int i = i0; i < i1; i++) h[i - i0] = height_at(height, i, nx, j, ny);
        return;
    }
    /* Otherwise neighbouring points share texels: the luma of both rows is
     * taken once per texel, CHUNK points at a time (they span at most two
     * texels a point, and x0 grows with i), then interpolated as in
     * height_at(), to the same bits. */
    int y0, y1;
    float fy;
    texel_pair(j, ny - 1, height->height, &y0, &y1, &fy);
    for (int c0 = i0; c0 < i1; c0 += CHUNK) {
        const int c1 = i1 - c0 < CHUNK ? i1 : c0 + CHUNK;
        int xa, xb, other;
        float f;
        texel_pair(c0, nx - 1, height->width, &xa, &other, &f);
        texel_pair(c1 - 1, nx - 1, height->width, &other, &xb, &f);
        float top[SPAN], bot[SPAN];
        for (int x = xa; x <= xb; x++) {
            top[x - xa] = height_texel(height, y0, x);
            bot[x - xa] = height_texel(height, y1, x);
        }
        for (int i = c0; i < c1; i++) {
            int x0, x1;
            float fx;
            texel_pair(i, nx - 1, height->width, &x0, &x1, &fx);
            float t = top[x0 - xa] + (top[x1 - xa] - top[x0 - xa]) * fx;
            float b = bot[x0 - xa] + (bot[x1 - xa] - bot[x0 - xa]) * fx;
            h[i - i0] = t + (b - t) * fy;
        }
    }
}

/* The normal at a column from its neighbour columns l, r and the height
 * differences (see below): the arithmetic of v3_normalize(v3_cross(T, B)),
 * written out on scalars so that the row loop vectorizes. */
static inline void normal_at(int nx, float by, int l, int r, float dzx, float dzy, float *ox, float *oy, float *oz)
{
    float tx = (2.0f * ((float)r / (float)(nx - 1)) - 1.0f) - (2.0f * ((float)l / (float)(nx - 1)) - 1.0f);
    float x = 0.0f * dzy - dzx * by, y = dzx * 0.0f - tx * dzy, z = tx * by - 0.0f * 0.0f;
    float len = sqrtf(x * x + y * y + z * z);
    float s = len > 0.0f ? 1.0f / len : 1.0f;
    *ox = x * s;
    *oy = y * s;
    *oz = z * s;
}

void dsp__grid_normal_row(int nx, int ny, float aspect, int j, const float *z_up, const float *z,
                          const float *z_down, float *ox, float *oy, float *oz, int stride)
{
    /* T = P(i+1, j) - P(i-1, j), B = P(i, j-1) - P(i, j+1), clamped at the
     * border (one-sided there); x and y of the quad are analytic. */
    int ju = j > 0 ? j - 1 : j, jd = j + 1 < ny ? j + 1 : j;
    float by = (aspect - 2.0f * aspect * ((float)ju / (float)(ny - 1))) -
               (aspect - 2.0f * aspect * ((float)jd / (float)(ny - 1)));
    enum { CHUNK = 256 };
    for (int i0 = 0; i0 < nx; i0 += CHUNK) {
        const int cnt = nx - i0 < CHUNK ? nx - i0 : CHUNK;
        float n[3][CHUNK];
        const int k0 = i0 == 0 ? 1 : 0, k1 = i0 + cnt == nx ? cnt - 1 : cnt;
        for (int k = k0; k < k1; k++) {   /* interior columns: l = i - 1, r = i + 1 */
            const int i = i0 + k;
            normal_at(nx, by, i - 1, i + 1, z[i + 1] - z[i - 1], z_up[i] - z_down[i], &n[0][k], &n[1][k], &n[2][k]);
        }
        const int border[2] = {i0 == 0 ? 0 : -1, i0 + cnt == nx ? nx - 1 : -1};   /* one-sided columns */
        for (int b = 0; b < 2; b++) {
            const int i = border[b], k = i - i0, l = i > 0 ? i - 1 : i, r = i + 1 < nx ? i + 1 : i;
            if (i >= 0) normal_at(nx, by, l, r, z[r] - z[l], z_up[i] - z_down[i], &n[0][k], &n[1][k], &n[2][k]);
        }
        for (int k = 0; k < cnt; k++) {
            ox[(size_t)(i0 + k) * stride] = n[0][k];
            oy[(size_t)(i0 + k) * stride] = n[1][k];
            oz[(size_t)(i0 + k) * stride] = n[2][k];
        }
    }
}

void dsp__grid_displace_rows(dsp__surface *g, const dsp_image *height, int row0, int row1)
{
    const float a = g->quad_aspect, k = g->strength, mid = g->midlevel;
    for (int j = row0; j < row1; j++) {
        const size_t n0 = (size_t)j * g->nx;
        float *h = g->h + n0, *pz = g->pos[2] + n0;
        if (height) {
            dsp__grid_height_row(height, g->nx, g->ny, j, 0, g->nx, h);
            for (int i = 0; i < g->nx; i++) {
                g->pos[0][n0 + i] = 2.0f * g->uv[2 * (n0 + i)] - 1.0f;
                g->pos[1][n0 + i] = a - 2.0f * a * g->uv[2 * (n0 + i) + 1];
            }
        }
        for (int i = 0; i < g->nx; i++) pz[i] = k * (h[i] - mid);
    }
}

void dsp__grid_normal_rows(dsp__surface *g, int row0, int row1)
{
    const size_t nx = (size_t)g->nx;
    const float *z = g->pos[2];
    for (int j = row0; j < row1; j++) {
        int ju = j > 0 ? j - 1 : j, jd = j + 1 < g->ny ? j + 1 : j;
        dsp__grid_normal_row(g->nx, g->ny, g->quad_aspect, j, z + ju * nx, z + j * nx, z + jd * nx,
                             g->nrm[0] + j * nx, g->nrm[1] + j * nx, g->nrm[2] + j * nx, 1);
    }
}
