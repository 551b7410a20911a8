/* scene.h - a dsp_scene with every default filled in (SPEC 1). */
#ifndef DSP_SCENE_H
#define DSP_SCENE_H

#include "core/mathx.h"

/* The scene as every stage reads it (`rs`): each field of dsp_scene with
 * its default made explicit, and the content keys of what the caller lent.
 * Once a call has resolved its scene, nothing inside the library reads the
 * caller's dsp_scene again. */
typedef struct dsp__resolved {
    const dsp_image *height_map, *logo, *env, *background_image;
    const dsp_mesh *mesh;        /* SPEC 9 in place of the quad, subdivided `subdiv` times */
    int subdiv;
    int width, height, grid_x, grid_y;  /* pixels, vertices */
    vec3 material, eye, target, up, background_color, rotate_deg;
    float strength, midlevel, fresnel_bias, fresnel_scale, fresnel_power, alpha_cutoff, env_yaw;
    float fov, near_plane, far_plane;
    float quad_aspect;           /* the quad's height / width: the logo's (SPEC 3) */
    int k;                       /* SPEC 10: k x k samples a pixel */
    dsp_background background;   /* never DSP_BACKGROUND_DEFAULT */
    /* core/content_key.h of the height map, logo and mesh at this call:
     * what the caches compare (dsp__scene_resolve only) */
    uint64_t height_key, logo_key, mesh_key;
} dsp__resolved;

/* The built-in height map and logo are this many texels a side. */
#define DSP__BUILTIN_SIDE 256

void dsp__scene_resolve(const dsp_scene *s, dsp__resolved *r);
/* Only what the surface needs (height map, grid, strength, aspect), as a
 * bake does: the images are not hashed, and neither the built-in logo nor
 * the environment is made. */
void dsp__scene_resolve_surface(const dsp_scene *s, dsp__resolved *r);
/* eye(t) of SPEC 4. */
vec3 dsp__default_eye(float t);

#endif
