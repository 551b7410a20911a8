/* shaders.h - the GLSL 3.30 of the OpenGL backend: SPEC 3 and 5 in the
 * vertex shader (displacement and central-difference normals from the height
 * texture, so an animated frame changes only uniforms), SPEC 6 and 7 in the
 * fragment shader. Bilinear filtering is done by hand with texelFetch, and
 * atan2 with the CPU's polynomial, so both backends compute the same
 * numbers; cube maps are GL cube-map textures, sampled by the hardware. */
#ifndef DSP_GL_SHADERS_H
#define DSP_GL_SHADERS_H

#define DSP__GLSL_COMMON                                                                     \
    "#version 330 core\n"                                                                    \
    "const float PI = 3.14159265358979;\n"                                                   \
    /* atan2 of SPEC 7, the polynomial of sample.h */                                       \
    "float atan2p(float y, float x) {\n"                                                     \
    "  float ax = abs(x), ay = abs(y), hi = max(ax, ay), lo = min(ax, ay);\n"                \
    "  float a = hi > 0.0 ? lo / hi : 0.0, s = a * a;\n"                                     \
    "  float r = a * (1.0 + s * (-0.3333314528 + s * (0.1999355085 + s * (-0.1420889944 +\n" \
    "            s * (0.1065626393 + s * (-0.0752896400 + s * (0.0429096138 +\n"            \
    "            s * (-0.0161657367 + s * 0.0028662257))))))));\n"                           \
    "  if (ay > ax) r = 0.5 * PI - r;\n"                                                     \
    "  if (x < 0.0) r = PI - r;\n"                                                           \
    "  return y < 0.0 ? -r : r;\n"                                                           \
    "}\n"                                                                                    \
    /* bilinear at texel coordinates p (centres at integers) over a w x h rect at o */      \
    "vec4 bilinear(sampler2D t, vec2 p, ivec2 o, ivec2 size, bool wrap_x) {\n"               \
    "  vec2 f0 = floor(p), f = p - f0;\n"                                                    \
    "  ivec2 a = ivec2(f0), b = a + 1;\n"                                                    \
    "  if (wrap_x) { a.x = ((a.x % size.x) + size.x) % size.x; b.x = ((b.x % size.x) + size.x) % size.x; }\n" \
    "  else { a.x = clamp(a.x, 0, size.x - 1); b.x = clamp(b.x, 0, size.x - 1); }\n"          \
    "  a.y = clamp(a.y, 0, size.y - 1); b.y = clamp(b.y, 0, size.y - 1);\n"                  \
    "  vec4 t00 = texelFetch(t, o + ivec2(a.x, a.y), 0), t10 = texelFetch(t, o + ivec2(b.x, a.y), 0);\n" \
    "  vec4 t01 = texelFetch(t, o + ivec2(a.x, b.y), 0), t11 = texelFetch(t, o + ivec2(b.x, b.y), 0);\n" \
    "  vec4 top = t00 + (t10 - t00) * f.x, bot = t01 + (t11 - t01) * f.x;\n"                 \
    "  return top + (bot - top) * f.y;\n"                                                    \
    "}\n"

/* Vertex stage; GRID: the quad's vertex (i, j) displaced here; else a mesh
 * displaced on the CPU (SPEC 9) with its position, normal and uv. */
static const char dsp__gl_vs[] =
    DSP__GLSL_COMMON
    "uniform int grid_mode;\n"
    "uniform ivec2 grid;                 // NX, NY\n"
    "uniform float aspect, strength, midlevel;\n"
    "uniform sampler2D height;           // luma, R32F\n"
    "uniform mat3 model;\n"
    "uniform mat4 view_proj;\n"
    "uniform vec3 eye;\n"
    "uniform vec3 fresnel;               // bias, scale, power\n"
    "layout(location = 0) in vec3 in_pos;   // grid: (i, j, 0)\n"
    "layout(location = 1) in vec3 in_nrm;\n"
    "layout(location = 2) in vec2 in_uv;\n"
    "out vec3 v_r;\n"
    "out float v_f;\n"
    "out vec2 v_uv;\n"
    "vec2 uv_of(ivec2 ij) { return vec2(ij) / vec2(grid - 1); }\n"
    "vec3 grid_pos(ivec2 ij) {\n"
    "  ij = clamp(ij, ivec2(0), grid - 1);\n"
    "  vec2 uv = uv_of(ij);\n"
    "  ivec2 hs = textureSize(height, 0);\n"
    "  vec2 p = uv * vec2(hs - 1);\n"
    "  vec2 f0 = min(floor(p), vec2(max(hs - 2, ivec2(0))));\n"
    "  ivec2 a = ivec2(f0), b = min(a + 1, hs - 1);\n"
    "  vec2 f = p - f0;\n"
    "  float h00 = texelFetch(height, a, 0).r, h10 = texelFetch(height, ivec2(b.x, a.y), 0).r;\n"
    "  float h01 = texelFetch(height, ivec2(a.x, b.y), 0).r, h11 = texelFetch(height, b, 0).r;\n"
    "  float top = h00 + (h10 - h00) * f.x, bot = h01 + (h11 - h01) * f.x;\n"
    "  float h = top + (bot - top) * f.y;\n"
    "  return vec3(2.0 * uv.x - 1.0, aspect - 2.0 * aspect * uv.y, strength * (h - midlevel));\n"
    "}\n"
    "void main() {\n"
    "  vec3 P, N;\n"
    "  if (grid_mode != 0) {\n"
    "    ivec2 ij = ivec2(in_pos.xy);\n"
    "    P = grid_pos(ij);\n"
    "    vec3 T = grid_pos(ij + ivec2(1, 0)) - grid_pos(ij - ivec2(1, 0));\n"
    "    vec3 B = grid_pos(ij - ivec2(0, 1)) - grid_pos(ij + ivec2(0, 1));\n"
    "    N = normalize(cross(T, B));\n"
    "    v_uv = uv_of(ij);\n"
    "  } else {\n"
    "    P = in_pos; N = in_nrm; v_uv = in_uv;\n"
    "  }\n"
    "  vec3 pw = model * P, nw = normalize(model * N), V = normalize(eye - pw);\n"
    "  float c = dot(nw, V);\n"
    "  v_r = 2.0 * c * nw - V;\n"
    "  float x = clamp(1.0 - c, 0.0, 1.0);\n"
    "  v_f = clamp(fresnel.x + fresnel.y * (x > 0.0 ? pow(x, fresnel.z) : 0.0), 0.0, 1.0);\n"
    "  gl_Position = view_proj * vec4(pw, 1.0);\n"
    "}\n";

/* Full-screen triangle for the background pass. */
static const char dsp__gl_vs_background[] =
    "#version 330 core\n"
    "void main() {\n"
    "  vec2 p = vec2((gl_VertexID & 1) * 4 - 1, (gl_VertexID & 2) * 2 - 1);\n"
    "  gl_Position = vec4(p, 0.0, 1.0);\n"
    "}\n";

/* Pixel stage. BACKGROUND: the pass that fills every pixel with bg. */
static const char dsp__gl_fs[] =
    DSP__GLSL_COMMON
    "uniform int background_pass;\n"
    "uniform int env_layout;             // 0 equirect (2D), else a cube map\n"
    "uniform sampler2D env2d;\n"
    "uniform samplerCube env_cube;\n"
    "uniform mat3 env_turn;              // Ry(-yaw)\n"
    "uniform sampler2D logo;\n"
    "uniform vec3 material;\n"
    "uniform float cutoff;\n"
    "uniform int bg_kind;                // 1 colour, 2 env, 3 image\n"
    "uniform vec3 bg_color;\n"
    "uniform sampler2D bg_image;\n"
    "uniform vec2 viewport;              // W, H\n"
    "uniform vec3 cam_right, cam_up, cam_fwd;\n"
    "uniform float tan_half_fov, aspect_wh;\n"
    "in vec3 v_r;\n"
    "in float v_f;\n"
    "in vec2 v_uv;\n"
    "out vec4 color;\n"
    "vec3 env(vec3 d) {\n"
    "  d = env_turn * d;\n"
    "  if (env_layout != 0) return texture(env_cube, vec3(d.x, d.y, -d.z)).rgb;\n"
    "  float h = sqrt(d.x * d.x + d.z * d.z);\n"
    "  float s = 0.5 + atan2p(d.x, -d.z) * (0.5 / PI);\n"
    "  float t = (h == 0.0 && d.y == 0.0) ? 0.5 : atan2p(h, d.y) * (1.0 / PI);\n"
    "  ivec2 size = textureSize(env2d, 0);\n"
    "  return bilinear(env2d, vec2(s, t) * vec2(size) - 0.5, ivec2(0), size, true).rgb;\n"
    "}\n"
    "vec3 background() {\n"
    "  vec2 px = gl_FragCoord.xy;        // row 0 at the top: the projection is flipped\n"
    "  if (bg_kind == 2) {\n"
    "    float x = (2.0 * px.x / viewport.x - 1.0) * tan_half_fov * aspect_wh;\n"
    "    float y = (1.0 - 2.0 * px.y / viewport.y) * tan_half_fov;\n"
    "    return env(cam_right * x + cam_up * y + cam_fwd);\n"
    "  }\n"
    "  if (bg_kind == 3) {\n"
    "    ivec2 size = textureSize(bg_image, 0);\n"
    "    return bilinear(bg_image, px / viewport * vec2(size) - 0.5, ivec2(0), size, false).rgb;\n"
    "  }\n"
    "  return bg_color;\n"
    "}\n"
    "void main() {\n"
    "  if (background_pass != 0) { color = vec4(background(), 1.0); return; }\n"
    "  ivec2 ls = textureSize(logo, 0);\n"
    "  vec4 L = bilinear(logo, v_uv * vec2(ls) - 0.5, ivec2(0), ls, false);\n"
    "  if (L.a <= cutoff) discard;\n"
    "  vec3 E = env(v_r) * material;\n"
    "  vec3 c1 = v_f * material + (1.0 - v_f) * E;\n"
    "  vec3 shade = c1 + L.rgb * (0.5 * c1 - c1);\n"
    "  color = vec4(L.a * shade + (1.0 - L.a) * background(), 1.0);\n"
    "}\n";

#endif
