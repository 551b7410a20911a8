/* scene.c - the SPEC defaults and the validation of a dsp_scene: every field
 * checked for NaN, infinity and range before anything is drawn, each error a
 * line naming the field. */
#include <math.h>

#include "core/content_key.h"
#include "core/error.h"
#include "scene.h"

static int finite3(dsp_vec3 v) { return isfinite(v.x) && isfinite(v.y) && isfinite(v.z); }
static int v3_is_zero(dsp_vec3 v) { return v.x == 0.0f && v.y == 0.0f && v.z == 0.0f; }

vec3 dsp__default_eye(float t) { return v3(1.25f * sinf(t), 1.25f * cosf(t * 0.5f), 1.5f); }

void dsp_scene_size(const dsp_scene *s, int *w, int *h)
{
    *w = s->width ? s->width : 1280;
    *h = s->height ? s->height : 720;
}

/* Every number of the scene, no image touched: what dsp_scene_resolve()
 * gives, and the resolvers below start from. */
static void resolve_numbers(const dsp_scene *s, dsp__resolved *r)
{
    /* The built-in logo and a mesh's plain one are square. */
    r->quad_aspect = s->logo ? (float)s->logo->height / (float)s->logo->width : 1.0f;
    r->grid_x = s->grid_x ? s->grid_x : (s->height_map ? s->height_map->width : DSP__BUILTIN_SIDE);
    r->grid_y = s->grid_y ? s->grid_y : (s->height_map ? s->height_map->height : DSP__BUILTIN_SIDE);
    const unsigned zero = s->zero_is_value;
    r->strength = s->strength != 0.0f || (zero & DSP_ZERO_STRENGTH) ? s->strength : 0.05f;
    dsp_scene_size(s, &r->width, &r->height);
    r->k = s->samples == 16 ? 4 : s->samples == 9 ? 3 : s->samples == 4 ? 2 : 1;
    r->material = !v3_is_zero(s->material) || (zero & DSP_ZERO_MATERIAL) ? s->material : v3(1.00f, 0.98f, 0.53f);
    r->fresnel_scale = s->fresnel_scale != 0.0f || (zero & DSP_ZERO_FRESNEL_SCALE) ? s->fresnel_scale : 1.0f;
    r->fresnel_power = s->fresnel_power != 0.0f ? s->fresnel_power : 2.0f;
    r->eye = !v3_is_zero(s->eye) || (zero & DSP_ZERO_EYE) ? s->eye : dsp__default_eye(s->time);
    r->up = v3_is_zero(s->up) ? v3(0, 1, 0) : s->up;
    r->fov = s->fov_deg != 0.0f ? s->fov_deg : 60.0f;
    r->near_plane = s->near_plane != 0.0f ? s->near_plane : 0.1f;
    r->far_plane = s->far_plane != 0.0f ? s->far_plane : 16.0f;
    r->background = s->background ? s->background : DSP_BACKGROUND_COLOR;
    r->background_color = s->background == DSP_BACKGROUND_DEFAULT ? v3(0.06f, 0.06f, 0.08f)
                                                                   : s->background_color;
    r->midlevel = s->midlevel;
    r->fresnel_bias = s->fresnel_bias;
    r->alpha_cutoff = s->alpha_cutoff;
    r->env_yaw = s->env_yaw;
    r->target = s->target;
    r->rotate_deg = s->rotate_deg;
    r->mesh = s->mesh;
    r->subdiv = s->subdiv;
    r->background_image = s->background_image;
    r->height_key = r->logo_key = r->mesh_key = 0;
}

void dsp__scene_resolve_surface(const dsp_scene *s, dsp__resolved *r)
{
    resolve_numbers(s, r);
    r->height_map = s->height_map ? s->height_map : dsp_builtin_height();
}

void dsp__scene_resolve(const dsp_scene *s, dsp__resolved *r)
{
    dsp__scene_resolve_surface(s, r);
    /* The built-in logo's disc would cut holes into a mesh: a mesh without a
     * logo gets a plain one (no decal, opaque). */
    static float plain_texel[4] = {0, 0, 0, 1};
    static const dsp_image plain = {.width = 1, .height = 1, .rgba = plain_texel};
    r->logo = s->logo ? s->logo : s->mesh ? &plain : dsp_builtin_logo();
    r->env = s->env ? s->env : dsp_builtin_env();
    r->height_key = dsp__asset_key(r->height_map);
    r->logo_key = dsp__asset_key(r->logo);
    r->mesh_key = dsp__mesh_key(r->mesh);
}

void dsp_scene_resolve(const dsp_scene *in, dsp_scene *out)
{
    dsp__resolved rs;
    resolve_numbers(in, &rs);
    *out = *in;
    out->width = rs.width;
    out->height = rs.height;
    if (!in->mesh) { out->grid_x = rs.grid_x; out->grid_y = rs.grid_y; }
    out->zero_is_value = DSP_ZERO_ALL;
    out->strength = rs.strength;
    out->material = rs.material;
    out->fresnel_scale = rs.fresnel_scale;
    out->fresnel_power = rs.fresnel_power;
    out->eye = rs.eye;
    out->up = rs.up;
    out->fov_deg = rs.fov;
    out->near_plane = rs.near_plane;
    out->far_plane = rs.far_plane;
    out->background = rs.background;
    out->background_color = rs.background_color;
    out->samples = rs.k * rs.k;
}

/* height: the image may be a height map's luma alone (channels 1), or its
 * 16-bit samples. */
static dsp_result check_image(const dsp_image *img, const char *what, int height, char *err, size_t n)
{
    if (img && img->samples16 && !(height && img->channels == 1 && !img->rgba))
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "%s image: 16-bit samples are a height map's alone (channels 1, "
                         "no rgba)", what);
    if (img && ((!img->rgba && !img->samples16) || img->width < 1 || img->height < 1 ||
                img->width > DSP_MAX_IMAGE_SIDE || img->height > DSP_MAX_IMAGE_SIDE))
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "%s image is empty or too large", what);
    if (img && img->channels != 0 && img->channels != 4 && !(height && img->channels == 1))
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "%s image: %d channels (%s)", what, img->channels,
                         height ? "RGBA, 4, or a height's 1" : "RGBA: 4");
    return DSP_OK;
}

#define BAD(...) return dsp__fail(err, n, DSP_ERR_INVALID_ARG, __VA_ARGS__)

dsp_result dsp_scene_check(const dsp_scene *s, char *err, size_t n)
{
    dsp_result r;
    if ((r = check_image(s->height_map, "height", 1, err, n)) ||
        (r = check_image(s->logo, "logo", 0, err, n)) ||
        (r = check_image(s->env, "environment", 0, err, n)) ||
        (r = check_image(s->background_image, "background", 0, err, n)))
        return r;
    dsp__resolved rs;
    dsp__scene_resolve(s, &rs);
    if (!rs.height_map || !rs.logo || !rs.env)
        return dsp__fail(err, n, DSP_ERR_NOMEM, "out of memory for the built-in assets");
    if (s->background == DSP_BACKGROUND_IMAGE && !s->background_image)
        BAD("background: image background without an image");
    if ((unsigned)s->background > DSP_BACKGROUND_IMAGE) BAD("background: unknown kind %d", (int)s->background);
    if (!isfinite(s->env_yaw) || fabsf(s->env_yaw) > 1e6f) BAD("env-yaw: must be a finite number of degrees");
    if (!finite3(s->background_color)) BAD("background: colour must be finite");
    if (!finite3(rs.material) || fabsf(rs.material.x) > 1e6f || fabsf(rs.material.y) > 1e6f ||
        fabsf(rs.material.z) > 1e6f)
        BAD("material: each component must be within +-1e6");
    if (!isfinite(rs.strength) || fabsf(rs.strength) > 1e4f) BAD("strength: must be finite, |S| <= 10000");
    if (!isfinite(s->midlevel) || fabsf(s->midlevel) > 1e4f) BAD("midlevel: must be finite, |M| <= 10000");
    if (!isfinite(s->fresnel_bias) || !isfinite(rs.fresnel_scale) || fabsf(s->fresnel_bias) > 1e6f ||
        fabsf(rs.fresnel_scale) > 1e6f)
        BAD("fresnel: bias and scale must be within +-1e6");
    if (!isfinite(rs.fresnel_power) || rs.fresnel_power <= 0.0f || rs.fresnel_power > 1e6f)
        BAD("fresnel: power must be in (0, 1e6]");
    if (!isfinite(s->alpha_cutoff) || s->alpha_cutoff < 0.0f || s->alpha_cutoff > 1.0f)
        BAD("cutoff: must be in [0, 1]");
    if (s->mesh) {
        if (!s->mesh->uv) BAD("mesh: no texture coordinates (uv) to displace by");
        if (!s->mesh->pos || !s->mesh->nrm || !s->mesh->idx || s->mesh->ntris == 0) BAD("mesh: empty");
        if (s->subdiv < 0 || s->subdiv > DSP_MAX_SUBDIV) BAD("subdiv: must be 0 .. %d", DSP_MAX_SUBDIV);
        if ((uint64_t)s->mesh->ntris << (2 * s->subdiv) > DSP_MAX_MESH_TRIANGLES)
            return dsp__fail(err, n, DSP_ERR_TOO_LARGE, "subdiv: %u triangles x 4^%d is above the limit of %u",
                             s->mesh->ntris, s->subdiv, DSP_MAX_MESH_TRIANGLES);
    } else if (rs.grid_x < 2 || rs.grid_y < 2 || rs.grid_x > DSP_MAX_GRID_SIDE || rs.grid_y > DSP_MAX_GRID_SIDE)
        BAD("grid: %dx%d is outside 2x2 .. %dx%d", rs.grid_x, rs.grid_y, DSP_MAX_GRID_SIDE, DSP_MAX_GRID_SIDE);
    if (rs.width < 1 || rs.height < 1 || rs.width > DSP_MAX_OUTPUT_SIDE || rs.height > DSP_MAX_OUTPUT_SIDE)
        BAD("size: %dx%d is outside 1x1 .. %dx%d", rs.width, rs.height, DSP_MAX_OUTPUT_SIDE,
            DSP_MAX_OUTPUT_SIDE);
    if (s->samples != 0 && s->samples != 1 && s->samples != 4 && s->samples != 9 && s->samples != 16)
        BAD("samples: %d is not 1, 4, 9 or 16", s->samples);
    if ((int64_t)rs.width * rs.k > DSP_MAX_OUTPUT_SIDE || (int64_t)rs.height * rs.k > DSP_MAX_OUTPUT_SIDE)
        BAD("samples: %d of a %dx%d image make it %dx%d, over %d a side", s->samples, rs.width, rs.height,
            rs.width * rs.k, rs.height * rs.k, DSP_MAX_OUTPUT_SIDE);
    if (!isfinite(s->time) || fabsf(s->time) > 1e7f) BAD("time: must be finite, |T| <= 1e7");
    if (!finite3(s->rotate_deg) || fabsf(s->rotate_deg.x) > 1e6f || fabsf(s->rotate_deg.y) > 1e6f ||
        fabsf(s->rotate_deg.z) > 1e6f)
        BAD("rotate: angles must be within +-1e6 degrees");
    if (!finite3(rs.eye) || !finite3(s->target) || !finite3(rs.up) || fabsf(rs.eye.x) > 1e6f ||
        fabsf(rs.eye.y) > 1e6f || fabsf(rs.eye.z) > 1e6f || fabsf(s->target.x) > 1e6f ||
        fabsf(s->target.y) > 1e6f || fabsf(s->target.z) > 1e6f)
        BAD("camera: eye, target and up must be finite (|x| <= 1e6)");
    vec3 fwd = v3_sub(s->target, rs.eye);
    if (v3_len(fwd) < 1e-6f) BAD("eye: equal to target");
    vec3 side = v3_cross(v3_normalize(fwd), v3_normalize(rs.up));
    if (v3_len(side) < 1e-6f) BAD("up: parallel to the view direction");
    if (!isfinite(rs.fov) || !(rs.fov >= DSP_MIN_FOV) || rs.fov >= 180.0f) BAD("fov: must be in [0.001, 180) degrees");
    if (!isfinite(rs.near_plane) || rs.near_plane <= 0.0f) BAD("near: must be > 0");
    if (!isfinite(rs.far_plane) || rs.far_plane <= rs.near_plane) BAD("far: must be > near");
    if (rs.far_plane / rs.near_plane > 1e7f) BAD("far/near: ratio above 1e7 leaves no depth precision");
    return DSP_OK;
}
