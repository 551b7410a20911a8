/* frame.c - the one complete description of a frame (dsp__frame) from a
 * resolved scene: the camera (view, projection, the basis of background
 * rays), the model rotation, the environment's layout and turn, the
 * shading constants; both backends draw from it. */
#include <string.h>

#include "pipeline.h"
#include "scene.h"

void dsp__frame_setup(const dsp__resolved *rs, dsp__frame *f)
{
    memset(f, 0, sizeof *f);
    f->width = rs->width;
    f->height = rs->height;
    f->tiles_x = (f->width + DSP__TILE - 1) / DSP__TILE;
    f->tiles_y = (f->height + DSP__TILE - 1) / DSP__TILE;
    f->view_aspect = (float)f->width / (float)f->height;
    mat4 view = dsp__look_at(rs->eye, rs->target, rs->up);
    mat4 proj = dsp__perspective(rs->fov, f->view_aspect, rs->near_plane, rs->far_plane);
    f->view_proj = dsp__mat4_mul(&proj, &view);
    f->model = dsp__model_rotation(rs->rotate_deg.x, rs->rotate_deg.y, rs->rotate_deg.z);
    f->eye = rs->eye;
    f->guard_x = 2.0f * DSP__GUARD_PX / (float)f->width - 1.0f;
    f->guard_y = 2.0f * DSP__GUARD_PX / (float)f->height - 1.0f;
    f->cam_fwd = v3_normalize(v3_sub(rs->target, rs->eye));
    f->cam_right = v3_normalize(v3_cross(f->cam_fwd, rs->up));
    f->cam_up = v3_cross(f->cam_right, f->cam_fwd);
    f->tan_half_fov = tanf(rs->fov * (DSP_PI / 360.0f));
    dsp__env_init(&f->env, rs->env, rs->env_yaw);
    f->logo = rs->logo;
    f->cutoff = rs->alpha_cutoff;
    f->material = rs->material;
    f->fresnel_bias = rs->fresnel_bias;
    f->fresnel_scale = rs->fresnel_scale;
    f->fresnel_power = rs->fresnel_power;
    f->background = rs->background;
    f->background_color = rs->background_color;
    f->background_image = rs->background_image;
    const float bc[3] = {f->background_color.x, f->background_color.y, f->background_color.z};
    for (int c = 0; c < 3; c++) f->background_rgba8[c] = dsp__unorm8(bc[c]);
    f->background_rgba8[3] = 255;
}
