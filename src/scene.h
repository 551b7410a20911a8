/* scene.h - a dsp_scene with every default filled in (SPEC 1). */
#ifndef DSP_SCENE_H
#define DSP_SCENE_H

#include "core/mathx.h"

/* Passed to the backends as `rs` (the scene as resolved), beside the
 * scene `s` itself. */
typedef struct dsp__resolved {
    const dsp_image *height_map, *logo, *env;
    int width, height, grid_x, grid_y;  /* pixels, vertices */
    vec3 material, eye, up, background_color;
    float strength, fresnel_scale, fresnel_power, fov, near_plane, far_plane;
    float quad_aspect;           /* the quad's height / width: the logo's (SPEC 3) */
    int k;                       /* SPEC 10: k x k samples a pixel */
    dsp_background background;   /* never DSP_BACKGROUND_DEFAULT */
} dsp__resolved;

/* The built-in height map and logo are this many texels a side. */
#define DSP__BUILTIN_SIDE 256

void dsp__scene_resolve(const dsp_scene *s, dsp__resolved *r);
/* Only what the surface needs (height map, grid, strength, aspect), as a
 * bake does: the rest of r is left alone, and neither the built-in logo nor
 * the environment is made. */
void dsp__scene_resolve_surface(const dsp_scene *s, dsp__resolved *r);
/* eye(t) of SPEC 4. */
vec3 dsp__default_eye(float t);

#endif
