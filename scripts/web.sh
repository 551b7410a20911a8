#!/bin/sh
# web.sh - `make web`: libdisplace's CPU renderer compiled to WebAssembly
# (SIMD128) by Debian's emscripten, with web/ (the page), into the static
# site build-web/site/: index.html at its root, nothing fetched from
# anywhere but the site itself. `make web` installs emscripten first.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=$ROOT/build-web
SITE=$OUT/site
command -v emcc > /dev/null || { echo "web: emcc not found: make web installs emscripten (scripts/deps.sh)" >&2; exit 1; }
# Debian's emscripten runs its tools with the node on PATH, which needs
# Debian's modules when it is another node.
export NODE_PATH=${NODE_PATH:-/usr/share/nodejs}
mkdir -p "$OUT/include" "$OUT/obj" "$SITE"
# headers of Debian's libraries the sources name, and no more of /usr/include
ln -sfn /usr/include/xxhash.h "$OUT/include/xxhash.h"
ln -sfn /usr/include/assimp "$OUT/include/assimp"
# The renderer's sources, both backends (GL on WebGL2): everything but the
# writers and the decoders that need libraries Debian has no WebAssembly
# build of (libpng, libjpeg, libtiff, OpenEXR: the page decodes PNG and
# JPEG with the browser, 16-bit PNGs with web/png16.js); the .hdr decoder
# is ours.
SOURCES="core/content_key core/dynlib core/error core/file core/limits core/mathx core/pool assets/builtin
    displace/grid displace/surface vertex/vertex vertex/vertex_stage bin/bin raster/raster raster/mask
    sample/sample shade/shade shade/shade_row mesh/subdiv mesh/mesh_load mesh/mesh_io terrain/terrain
    terrain/tin scene kernels frame render cpu/cpu_backend anim/animation gl/gl_backend gl/gl_context_web load/hdr
    load/image_buffer gl/shader_source"
FLAGS="-std=c11 -O3 -msimd128 -DNDEBUG -D_POSIX_C_SOURCE=200809L -D_GNU_SOURCE -Wall -Wextra -Werror
    -DDSP_SONAME_ASSIMP=\"libassimp.so.5\" -I$ROOT/include -I$ROOT/src -I$OUT/include"
objs=""
for s in $SOURCES; do
    o=$OUT/obj/$(echo "$s" | tr / _).o
    emcc $FLAGS -c "$ROOT/src/$s.c" -o "$o"
    objs="$objs $o"
done
emcc $FLAGS -c "$ROOT/web/glue.c" -o "$OUT/obj/glue.o"
emcc -O3 -msimd128 $objs "$OUT/obj/glue.o" -o "$SITE/displace.js" \
    -sMIN_WEBGL_VERSION=2 -sMAX_WEBGL_VERSION=2 -sMODULARIZE=1 -sEXPORT_NAME=Displace -sENVIRONMENT=web,node -sALLOW_MEMORY_GROWTH=1 -sMAXIMUM_MEMORY=2GB \
    -sEXPORTED_FUNCTIONS=_web_init,_web_reset,_web_set,_web_image,_web_frame,_web_error,_web_build,_web_device,_web_shader,_web_hdr,_malloc,_free \
    -sEXPORTED_RUNTIME_METHODS=cwrap,UTF8ToString
cp "$ROOT/web/index.html" "$ROOT/web/app.js" "$ROOT/web/png16.js" "$ROOT/web/style.css" "$SITE/"
echo "web: $SITE (serve it: python3 -m http.server -d $SITE 8000)"
