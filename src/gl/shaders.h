/* shaders.h - the GLSL 3.30 of the OpenGL backend: SPEC 5 in the vertex
 * shader (of the positions and normals the CPU displaced), SPEC 6 and 7 in
 * the fragment shader. Textures are filtered by GL (bilinear, clamped, the
 * equirectangular map repeating in s: SPEC 7's rule exactly, to the GPU's
 * weight precision); atan2 is the CPU's polynomial, so both backends take
 * the same texel coordinates. */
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
    "  return texture(env_map, vec2(s, t)).rgb;\n"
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
    "vec3 background() { return texture(bg_image, gl_FragCoord.xy / viewport).rgb; }\n"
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
    "  vec4 L = texture(logo, v_uv);\n"
    "  if (L.a <= cutoff) discard;\n"
    "  vec3 E = env(v_r) * material;\n"
    "  vec3 c1 = v_f * material + (1.0 - v_f) * E;\n"
    "  vec3 shade = c1 + L.rgb * (0.5 * c1 - c1);\n"
    "  color = vec4(L.a * shade + (1.0 - L.a) * background(), 1.0);\n"
    "}\n"
    "#endif\n";

#endif
