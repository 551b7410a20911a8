#!/bin/sh
# test_install.sh BUILD SOURCE DATA [CFLAGS] - `cmake --install` into a
# temporary prefix, then the examples built against it four ways:
# pkg-config (shared; run without LD_LIBRARY_PATH: the rpath finds it),
# pkg-config --static displace-static (libdisplace.a, nothing else said),
# and a CMake project with find_package(displace CONFIG), displace::displace
# and displace::displace_static; each run, its output compared byte for
# byte with the displace program's for the same job. The command line
# itself (cli/) is built against the installed header and library alone
# and renders the same bytes. Also: the shared library exports dsp_ names
# only, and dsp_version() is there.
set -u
BUILD=$1
SRC=$2
DATA=$3
CFLAGS=${4:-}
. "$(dirname "$0")/lib.sh"
P="$T/prefix"
cmake --install "$BUILD" --prefix "$P" > "$T/install.log" 2>&1
check '[ $? -eq 0 ]' "cmake --install failed: $(tail -3 "$T/install.log")"
LIB=$(ls -d "$P"/lib* | head -1)
for f in bin/displace include/displace.h share/man/man1/displace.1 share/man/man1/displace-bake.1 \
         share/bash-completion/completions/displace share/doc/displace/LICENSE; do check '[ -f "$P/$f" ]' "not installed: $f"; done
for f in libdisplace.so.0 libdisplace.a pkgconfig/displace.pc cmake/displace/displaceConfig.cmake; do
    check '[ -e "$LIB/$f" ]' "not installed: $LIB/$f"
done
private=$(nm -D --defined-only "$LIB/libdisplace.so.0" | awk '{ print $3 }' | grep -c '^dsp__')
public=$(nm -D --defined-only "$LIB/libdisplace.so.0" | awk '{ print $3 }' | grep -c '^dsp_[a-z]')
other=$(nm -D --defined-only "$LIB/libdisplace.so.0" | awk '$2 ~ /[TDB]/ { print $3 }' | grep -vc '^dsp_')
check '[ "$private" -eq 0 ] && [ "$public" -gt 20 ] && [ "$other" -eq 0 ]' \
    "exports: $private private dsp__, $public public, $other others"
nm -D --defined-only "$LIB/libdisplace.so.0" | grep -q ' dsp_version$' || bad "no dsp_version"

# The reference outputs, from the installed program.
"$P/bin/displace" render --size 640x480 --time 1 -o "$T/ref.png" > /dev/null || bad "displace render failed"
"$P/bin/displace" bake -q --height "$DATA/height-earth-gebco-16bit.png" --max-error 0.01 -o "$T/ref.ply" > /dev/null ||
    bad "displace bake failed"

export PKG_CONFIG_PATH="$LIB/pkgconfig"
pkg-config --exists displace || bad "pkg-config does not find displace"
# 1. shared, through pkg-config
for ex in render_frame bake_terrain own_buffers animate_loop; do
    cc $CFLAGS "$SRC/examples/$ex.c" $(pkg-config --cflags --libs displace) -lm -o "$T/$ex" 2> "$T/cc.log"
    check '[ $? -eq 0 ]' "pkg-config build of $ex: $(head -3 "$T/cc.log")"
done
env -u LD_LIBRARY_PATH "$T/render_frame" "$T/shared.png" && cmp -s "$T/shared.png" "$T/ref.png" ||
    bad "render_frame (shared, found by its rpath) differs from displace render"
LD_LIBRARY_PATH="$LIB" "$T/bake_terrain" "$DATA/height-earth-gebco-16bit.png" "$T/shared.ply" 0.01 > /dev/null &&
    cmp -s "$T/shared.ply" "$T/ref.ply" || bad "bake_terrain (shared) differs from displace bake"
LD_LIBRARY_PATH="$LIB" "$T/own_buffers" "$T/own.png" "$T/own_height.png" &&
    "$P/bin/displace" render --height "$T/own_height.png" --size 320x240 -o "$T/own_ref.png" &&
    cmp -s "$T/own.png" "$T/own_ref.png" || bad "own_buffers differs from displace render of its height map"
mkdir "$T/loop"
LD_LIBRARY_PATH="$LIB" "$T/animate_loop" "$T/loop" 3 &&
    "$P/bin/displace" animate --quiet --size 320x240 --fps 30 --pulse 120 --duration 0.1 -o "$T/loop_ref/%04d.png" &&
    cmp -s "$T/loop/0002.png" "$T/loop_ref/0002.png" || bad "animate_loop frame 2 differs from displace animate"
# 2. static, through pkg-config --static displace-static alone
cc $CFLAGS "$SRC/examples/render_frame.c" $(pkg-config --static --cflags --libs displace-static) -o "$T/render_static" \
    2> "$T/cc.log"
check '[ $? -eq 0 ]' "pkg-config --static build: $(head -3 "$T/cc.log")"
ldd "$T/render_static" 2>/dev/null | grep -q libdisplace && bad "the static build links libdisplace.so"
"$T/render_static" "$T/static.png" && cmp -s "$T/static.png" "$T/ref.png" || bad "render_frame (static) differs"
# 3. CMake, find_package(displace CONFIG)
mkdir "$T/cm"
cat > "$T/cm/CMakeLists.txt" <<CM
cmake_minimum_required(VERSION 3.18)
project(uses_displace C)
find_package(displace 0.2 CONFIG REQUIRED)
add_executable(render_frame "$SRC/examples/render_frame.c")
target_link_libraries(render_frame PRIVATE displace::displace)
add_executable(render_static "$SRC/examples/render_frame.c")
target_link_libraries(render_static PRIVATE displace::displace_static)
CM
cmake -S "$T/cm" -B "$T/cm/build" -DCMAKE_PREFIX_PATH="$P" -DCMAKE_C_FLAGS="$CFLAGS" > "$T/cm.log" 2>&1 &&
    cmake --build "$T/cm/build" >> "$T/cm.log" 2>&1
check '[ $? -eq 0 ]' "find_package build: $(tail -5 "$T/cm.log")"
"$T/cm/build/render_frame" "$T/cmake.png" && cmp -s "$T/cmake.png" "$T/ref.png" || bad "render_frame (CMake) differs"
ldd "$T/cm/build/render_static" 2>/dev/null | grep -q libdisplace && bad "displace::displace_static links libdisplace.so"
"$T/cm/build/render_static" "$T/cmake_static.png" && cmp -s "$T/cmake_static.png" "$T/ref.png" ||
    bad "render_frame (CMake, displace::displace_static) differs"
# 4. the command line on the public API: cli/ and the installed library only
# (no include path into src/; the viewer's SDL part left out)
cc $CFLAGS -std=c11 -D_POSIX_C_SOURCE=200809L -DDSP_SONAME_SNDFILE='"libsndfile.so.1"' \
    $(ls "$SRC"/cli/*.c | grep -v -e view.c -e view_panel.c -e overlay.c) \
    $(pkg-config --cflags displace sndfile libcjson) $(pkg-config --libs displace libcjson) -ldl -lm -o "$T/cli" \
    2> "$T/cc.log"
check '[ $? -eq 0 ]' "cli/ against the installed library: $(head -5 "$T/cc.log")"
"$T/cli" render --size 640x480 --time 1 -o "$T/cli.png" && cmp -s "$T/cli.png" "$T/ref.png" ||
    bad "cli/ built against the installed library renders differently"
finish test_install
