/* shaders.h - the GLSL of the OpenGL backend (3.30 core, or ES 3.00 in the
 * browser: the same source after the context's #version line): SPEC 5 in
 * the vertex shader (of the positions and normals the CPU displaced), SPEC
 * 6 and 7 in the fragment shader. 2D textures are filtered in the shader,
 * four taps in float (SPEC 7's bilinear as the CPU's sample.h does it:
 * clamped, the equirectangular map repeating in s); cube maps by GL; atan2
 * is the CPU's polynomial, so both backends take the same texel
 * coordinates. */
#ifndef DSP_GL_SHADERS_H
#define DSP_GL_SHADERS_H

/* Every source below follows "#version 330 core\n" and its defines. */

/* Vertex stage: a vertex of the displaced surface, as six floats (the
 * grid's arrays) and its texture coordinates. */
#define DSP__GLSL_VERTEX_IN                                                                   \
    "layout(location = 0) in float px;\n"                                                     \
    "layout(location = 1) in float py;\n"                                                     \
    "layout(location = 2) in float pz;\n"                                                     \
    "layout(location = 3) in float nx;\n"                                                     \
    "layout(location = 4) in float ny;\n"                                                     \
    "layout(location = 5) in float nz;\n"                                                     \
    "layout(location = 6) in vec2 in_uv;\n"                                                   \
    "uniform mat3 model;\n"                                                                   \
    "uniform mat4 view_proj;\n"

static const char dsp__gl_vs[] =
    DSP__GLSL_VERTEX_IN
    "uniform vec3 eye;\n"
    "uniform vec3 fresnel;               // bias, scale, power\n"
    "out vec3 v_r;\n"
    "out float v_f;\n"
    "out vec2 v_uv;\n"
    "void main() {\n"
    "  vec3 pw = model * vec3(px, py, pz), nw = normalize(model * vec3(nx, ny, nz)), V = normalize(eye - pw);\n"
    "  float c = dot(nw, V);\n"
    "  v_r = 2.0 * c * nw - V;\n"
    "  float x = clamp(1.0 - c, 0.0, 1.0);\n"
    "  v_f = clamp(fresnel.x + fresnel.y * (x > 0.0 ? pow(x, fresnel.z) : 0.0), 0.0, 1.0);\n"
    "  v_uv = in_uv;\n"
    "  gl_Position = view_proj * vec4(pw, 1.0);\n"
    "}\n";

/* The plain draw: the same vertices, one varying. */
static const char dsp__gl_vs_plain[] =
    DSP__GLSL_VERTEX_IN
    "out vec3 v_n;\n"
    "void main() {\n"
    "  v_n = vec3(nx, ny, nz);\n"
    "  gl_Position = view_proj * vec4(model * vec3(px, py, pz), 1.0);\n"
    "}\n";

static const char dsp__gl_fs_plain[] =
    "in vec3 v_n;\n"
    "out vec4 color;\n"
    "void main() { color = vec4(0.5 * v_n + 0.5, 1.0); }\n";

/* Full-screen triangle for the background pass. */
static const char dsp__gl_vs_background[] =
    "void main() {\n"
    "  vec2 p = vec2((gl_VertexID & 1) * 4 - 1, (gl_VertexID & 2) * 2 - 1);\n"
    "  gl_Position = vec4(p, 0.0, 1.0);\n"
    "}\n";

/* Pixel stage, compiled once per variant: after the #version line come
 * "#define BACKGROUND_PASS 0|1" (the pass that fills every pixel with the
 * background, for the env and image kinds; a colour is a clear),
 * "#define BG_KIND 1|2|3" (colour, env, image) and "#define ENV_CUBE 0|1",
 * so that a frame runs only its own code: llvmpipe ran both sides of an
 * uniform if, and the unused env background cost a third of a frame. */
static const char dsp__gl_fs[] =
    "const float PI = 3.14159265358979;\n"
    /* atan2 of SPEC 7, the polynomial of sample.h */
    "float atan2p(float y, float x) {\n"
    "  float ax = abs(x), ay = abs(y), hi = max(ax, ay), lo = min(ax, ay);\n"
    "  float a = hi > 0.0 ? lo / hi : 0.0, s = a * a;\n"
    "  float r = a * (1.0 + s * (-0.3333314528 + s * (0.1999355085 + s * (-0.1420889944 +\n"
    "            s * (0.1065626393 + s * (-0.0752896400 + s * (0.0429096138 +\n"
    "            s * (-0.0161657367 + s * 0.0028662257))))))));\n"
    "  if (ay > ax) r = 0.5 * PI - r;\n"
    "  if (x < 0.0) r = PI - r;\n"
    "  return y < 0.0 ? -r : r;\n"
    "}\n"
    /* SPEC 7's bilinear at texel coordinates (x, y), in float as sample.h
     * does it (dsp__pairs), from four texelFetch taps: the GPU's filter
     * weights have as few as 8 fractional bits (SwiftShader's do), which
     * moves the logo's edges by up to a texel's 1/256 */
    "void pair_clamp(float x, int n, out int a, out int b, out float w) {\n"
    "  float v = clamp(x, -1.0, float(n)), f = floor(v);\n"
    "  w = v - f;\n"
    "  a = clamp(int(f), 0, n - 1);\n"
    "  b = min(int(f) + 1, n - 1);\n"
    "}\n"
    "void pair_repeat(float x, int n, out int a, out int b, out float w) {\n"
    "  float fs = float(n), v = clamp(x, -1e7, 1e7);\n"
    "  v -= fs * floor(v * (1.0 / fs));\n"
    "  float f = floor(v);\n"
    "  w = v - f;\n"
    "  a = int(f) >= n ? int(f) - n : max(int(f), 0);\n"
    "  b = a + 1 >= n ? a + 1 - n : a + 1;\n"
    "}\n"
    "vec4 bilinear(sampler2D t, vec2 x, bool repeat_s) {\n"
    "  ivec2 n = textureSize(t, 0);\n"
    "  int x0, x1, y0, y1;\n"
    "  float fx, fy;\n"
    "  if (repeat_s) pair_repeat(x.x, n.x, x0, x1, fx); else pair_clamp(x.x, n.x, x0, x1, fx);\n"
    "  pair_clamp(x.y, n.y, y0, y1, fy);\n"
    "  vec4 a = texelFetch(t, ivec2(x0, y0), 0), b = texelFetch(t, ivec2(x1, y0), 0);\n"
    "  vec4 c = texelFetch(t, ivec2(x0, y1), 0), d = texelFetch(t, ivec2(x1, y1), 0);\n"
    "  vec4 top = a + (b - a) * fx, bot = c + (d - c) * fx;\n"
    "  return top + (bot - top) * fy;\n"
    "}\n"
    "uniform mat3 env_turn;              // Ry(-yaw)\n"
    "#if ENV_CUBE\n"
    "uniform samplerCube env_map;\n"
    "vec3 env(vec3 d) { d = env_turn * d; return texture(env_map, vec3(d.x, d.y, -d.z)).rgb; }\n"
    "#else\n"
    "uniform sampler2D env_map;          // s repeats, t is clamped\n"
    "vec3 env(vec3 d) {\n"
    "  d = env_turn * d;\n"
    "  float h = sqrt(d.x * d.x + d.z * d.z);\n"
    "  float s = 0.5 + atan2p(d.x, -d.z) * (0.5 / PI);\n"
    "  float t = (h == 0.0 && d.y == 0.0) ? 0.5 : atan2p(h, d.y) * (1.0 / PI);\n"
    "  return bilinear(env_map, vec2(s, t) * vec2(textureSize(env_map, 0)) - 0.5, true).rgb;\n"
    "}\n"
    "#endif\n"
    "uniform vec2 viewport;              // W, H\n"
    "#if BG_KIND == 1\n"
    "uniform vec3 bg_color;\n"
    "vec3 background() { return bg_color; }\n"
    "#elif BG_KIND == 2\n"
    "uniform vec3 cam_right, cam_up, cam_fwd;\n"
    "uniform float tan_half_fov, view_aspect;\n"
    "vec3 background() {\n"
    "  vec2 px = gl_FragCoord.xy;        // row 0 at the top: the projection is flipped\n"
    "  float x = (2.0 * px.x / viewport.x - 1.0) * tan_half_fov * view_aspect;\n"
    "  float y = (1.0 - 2.0 * px.y / viewport.y) * tan_half_fov;\n"
    "  return env(cam_right * x + cam_up * y + cam_fwd);\n"
    "}\n"
    "#else\n"
    "uniform sampler2D bg_image;\n"
    "vec3 background() {\n"
    "  return bilinear(bg_image, gl_FragCoord.xy / viewport * vec2(textureSize(bg_image, 0)) - 0.5, false).rgb;\n"
    "}\n"
    "#endif\n"
    "out vec4 color;\n"
    "#if BACKGROUND_PASS\n"
    "void main() { color = vec4(background(), 1.0); }\n"
    "#else\n"
    "uniform sampler2D logo;\n"
    "uniform vec3 material;\n"
    "uniform float cutoff;\n"
    "in vec3 v_r;\n"
    "in float v_f;\n"
    "in vec2 v_uv;\n"
    "void main() {\n"
    "  vec4 L = bilinear(logo, v_uv * vec2(textureSize(logo, 0)) - 0.5, false);\n"
    "  if (L.a <= cutoff) discard;\n"
    "  vec3 E = env(v_r) * material;\n"
    "  vec3 c1 = v_f * material + (1.0 - v_f) * E;\n"
    "  vec3 shade = c1 + L.rgb * (0.5 * c1 - c1);\n"
    "  color = vec4(L.a * shade + (1.0 - L.a) * background(), 1.0);\n"
    "}\n"
    "#endif\n";

#endif
