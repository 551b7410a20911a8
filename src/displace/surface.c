/* surface.c - the displaced surface a frame draws (dsp__surface): the
 * quad's grid (displaced by grid.c, on the caller's threads) or a SPEC 9
 * mesh (displaced by mesh/subdiv.c) fitted into the unit sphere; and the
 * rule, shared by both backends, of when it must be made again. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pipeline.h"
#include "scene.h"

void dsp__surface_free(dsp__surface *g)
{
    unsigned version = g->uv_version;
    for (int k = 0; k < 3; k++) { free(g->pos[k]); free(g->nrm[k]); }
    free(g->uv);
    free(g->h);
    free(g->idx);
    memset(g, 0, sizeof *g);
    g->uv_version = version + 1;
}

/* The displaced mesh (SPEC 9) in place of the quad, fitted into the unit
 * sphere the camera defaults frame (by the bounds of the undisplaced mesh,
 * so an animated strength does not move it). */
static dsp_result set_mesh(dsp__surface *g, const dsp_mesh *m, int subdiv, const dsp_image *height,
                           float strength, float midlevel)
{
    dsp_mesh d;
    dsp_result r = dsp_mesh_displace(m, subdiv, height, strength, midlevel, &d, NULL, 0);
    if (r != DSP_OK) return r;
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t v = 0; v < m->nverts; v++)
        for (int k = 0; k < 3; k++) {
            lo[k] = fminf(lo[k], m->pos[3 * (size_t)v + k]);
            hi[k] = fmaxf(hi[k], m->pos[3 * (size_t)v + k]);
        }
    float c[3], r2 = 0;
    for (int k = 0; k < 3; k++) { c[k] = 0.5f * (lo[k] + hi[k]); r2 += 0.25f * (hi[k] - lo[k]) * (hi[k] - lo[k]); }
    float scale = r2 > 0 ? 1.0f / sqrtf(r2) : 1.0f;
    dsp__surface_free(g);
    size_t n = d.nverts;
    int ok = 1;
    for (int k = 0; k < 3; k++) {
        ok &= (g->pos[k] = malloc(n * sizeof(float))) != NULL;
        ok &= (g->nrm[k] = malloc(n * sizeof(float))) != NULL;
    }
    ok &= (g->uv = malloc(n * 2 * sizeof(float))) != NULL;
    ok &= (g->idx = malloc((size_t)d.ntris * 3 * sizeof(uint32_t))) != NULL;
    if (!ok) { dsp__surface_free(g); dsp_mesh_free(&d); return DSP_ERR_NOMEM; }
    for (size_t v = 0; v < n; v++) {
        for (int k = 0; k < 3; k++) {
            g->pos[k][v] = (d.pos[3 * v + k] - c[k]) * scale;
            g->nrm[k][v] = d.nrm[3 * v + k];
        }
    }
    memcpy(g->uv, d.uv, n * 2 * sizeof(float));
    memcpy(g->idx, d.idx, (size_t)d.ntris * 3 * sizeof(uint32_t));
    g->nverts = (int)n;
    g->ntris = d.ntris;
    g->subdiv = subdiv;
    g->strength = strength;
    g->midlevel = midlevel;
    dsp_mesh_free(&d);
    return DSP_OK;
}

/* The rule: the surface is made again when what it was computed from
 * changed, compared by content (the keys of rs), whatever the addresses. */
dsp_result dsp__surface_update(dsp__surface *g, const dsp__resolved *rs, const dsp_image **sample, int *displace)
{
    *sample = NULL;
    *displace = 0;
    if (rs->mesh) {
        if (g->mesh_key == rs->mesh_key && g->subdiv == rs->subdiv && g->height_key == rs->height_key &&
            g->strength == rs->strength && g->midlevel == rs->midlevel)
            return DSP_OK;
        dsp_result e = set_mesh(g, rs->mesh, rs->subdiv, rs->height_map, rs->strength, rs->midlevel);
        if (e == DSP_OK) {
            g->mesh_key = rs->mesh_key;
            g->height_key = rs->height_key;
            g->pos_version++;
        }
        return e;
    }
    if (!g->mesh_key && g->nx == rs->grid_x && g->ny == rs->grid_y && g->height_key == rs->height_key &&
        g->quad_aspect == rs->quad_aspect && g->strength == rs->strength && g->midlevel == rs->midlevel)
        return DSP_OK;
    if (!dsp__grid_reserve(g, rs->grid_x, rs->grid_y)) return DSP_ERR_NOMEM;
    /* The height samples stay while the map and grid do: an animated
     * strength or midlevel recomputes positions and normals only. */
    *sample = g->height_key != rs->height_key || g->quad_aspect != rs->quad_aspect ? rs->height_map : NULL;
    g->height_key = rs->height_key;
    g->quad_aspect = rs->quad_aspect;
    g->strength = rs->strength;
    g->midlevel = rs->midlevel;
    g->pos_version++;
    *displace = 1;
    return DSP_OK;
}
