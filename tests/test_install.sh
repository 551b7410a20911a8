#!/bin/sh
# test_install.sh BUILD SOURCE DATA [CFLAGS] - `cmake --install` into a
# temporary prefix, then the examples built against it three ways:
# pkg-config (shared), pkg-config --static (libdisplace.a), and a CMake
# project with find_package(displace CONFIG); each run, its output compared
# byte for byte with the displace program's for the same job. Also: the
# shared library exports dsp_ names only, and dsp_version() is there.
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
LD_LIBRARY_PATH="$LIB" "$T/render_frame" "$T/shared.png" && cmp -s "$T/shared.png" "$T/ref.png" ||
    bad "render_frame (shared) differs from displace render"
LD_LIBRARY_PATH="$LIB" "$T/bake_terrain" "$DATA/height-earth-gebco-16bit.png" "$T/shared.ply" 0.01 > /dev/null &&
    cmp -s "$T/shared.ply" "$T/ref.ply" || bad "bake_terrain (shared) differs from displace bake"
LD_LIBRARY_PATH="$LIB" "$T/own_buffers" "$T/own.png" "$T/own_height.png" &&
    "$P/bin/displace" render --height "$T/own_height.png" --size 320x240 -o "$T/own_ref.png" &&
    cmp -s "$T/own.png" "$T/own_ref.png" || bad "own_buffers differs from displace render of its height map"
mkdir "$T/loop"
LD_LIBRARY_PATH="$LIB" "$T/animate_loop" "$T/loop" 3 &&
    "$P/bin/displace" animate --quiet --size 320x240 --fps 30 --pulse 120 --duration 0.1 -o "$T/loop_ref/%04d.png" &&
    cmp -s "$T/loop/0002.png" "$T/loop_ref/0002.png" || bad "animate_loop frame 2 differs from displace animate"
# 2. static, through pkg-config --static: libdisplace.a and its private dependencies
libs=$(pkg-config --static --libs displace | sed 's/-ldisplace/-l:libdisplace.a/')
cc $CFLAGS "$SRC/examples/render_frame.c" $(pkg-config --cflags displace) $libs -o "$T/render_static" 2> "$T/cc.log"
check '[ $? -eq 0 ]' "pkg-config --static build: $(head -3 "$T/cc.log")"
ldd "$T/render_static" 2>/dev/null | grep -q libdisplace && bad "the static build links libdisplace.so"
"$T/render_static" "$T/static.png" && cmp -s "$T/static.png" "$T/ref.png" || bad "render_frame (static) differs"
# 3. CMake, find_package(displace CONFIG)
mkdir "$T/cm"
cat > "$T/cm/CMakeLists.txt" <<CM
cmake_minimum_required(VERSION 3.18)
project(uses_displace C)
find_package(displace 0.1 CONFIG REQUIRED)
add_executable(render_frame "$SRC/examples/render_frame.c")
target_link_libraries(render_frame PRIVATE displace::displace)
CM
cmake -S "$T/cm" -B "$T/cm/build" -DCMAKE_PREFIX_PATH="$P" -DCMAKE_C_FLAGS="$CFLAGS" > "$T/cm.log" 2>&1 &&
    cmake --build "$T/cm/build" >> "$T/cm.log" 2>&1
check '[ $? -eq 0 ]' "find_package build: $(tail -5 "$T/cm.log")"
"$T/cm/build/render_frame" "$T/cmake.png" && cmp -s "$T/cmake.png" "$T/ref.png" || bad "render_frame (CMake) differs"
finish test_install
