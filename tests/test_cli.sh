#!/bin/sh
# test_cli.sh DISPLACE SHARED_DATA - the command line: help and version,
# and every bad input of the issue: one error line on stderr, exit 2 for
# usage errors and 1 for failures, and no output file created or touched.
set -u
BIN=$1
DATA=$2
MAKE_PNG=$3
PEAK_RSS=$4
SANITIZED=$5   # 1 under ASan: no process total there (its shadow memory counts)
. "$(dirname "$0")/lib.sh"

# expect CODE ARGS...: runs `displace render ARGS -o $T/out.png` next to an
# existing output, checks status, a single stderr line, output untouched.
expect() {
    code=$1; shift
    echo keep > "$T/out.png"
    "$BIN" render --size 64x48 "$@" -o "$T/out.png" > "$T/stdout" 2> "$T/stderr"
    rc=$?
    lines=$(wc -l < "$T/stderr")
    if [ "$rc" -ne "$code" ]; then bad "render $* -> exit $rc, want $code: $(cat "$T/stderr")"
    elif [ "$lines" -ne 1 ]; then bad "render $* -> $lines stderr lines: $(cat "$T/stderr")"
    elif [ "$(cat "$T/out.png")" != keep ]; then bad "render $* touched the output"
    elif ls "$T" | grep -q 'out.png.tmp'; then bad "render $* left a temporary file"
    else ok; fi
}

# status CODE ARGS...: the whole command line, status only.
status() {
    code=$1; shift
    "$BIN" "$@" > "$T/stdout" 2> "$T/stderr"
    rc=$?
    if [ "$rc" -eq "$code" ]; then ok; else bad "displace $* -> exit $rc, want $code"; fi
}

# Help, version, commands.
status 0 --help
grep -q "displace render" "$T/stdout" && ok || bad "--help lacks render"
status 0 --version
grep -q "^displace [0-9]" "$T/stdout" && ok || bad "--version: $(cat "$T/stdout")"
grep -q "kernels: .*generic.*backends: cpu" "$T/stdout" && ok || bad "--version lacks kernels and backends: $(cat "$T/stdout")"
DISPLACE_CPU=generic "$BIN" --version | grep -q "kernels: generic (this CPU)" && ok || bad "--version under DISPLACE_CPU=generic"
# Start-up: the libraries of meshes, TIFF, audio and the window are opened
# on first use, never linked (with theirs they were 17 of 20 ms a run).
command -v readelf > /dev/null || { bad "readelf (binutils) not found"; }
needed=$(readelf -d "$BIN" | grep NEEDED | grep -iE 'assimp|tiff|sndfile|SDL2')
[ -z "$needed" ] && ok || bad "linked at start: $needed"

status 0 render --help
grep -q -- "--fresnel" "$T/stdout" && ok || bad "render --help lacks --fresnel"
status 0 bench --help
status 2
status 2 frobnicate
status 2 render --size 64x48
status 2 bench --frames 0
# bench: a row a mode; on GL also the plain draw of the same triangles, the
# effect's time over it and the driver's name for the device (no numbers
# checked: a benchmark, not a test)
"$BIN" bench --size 64x48 --frames 2 --threads 1 > "$T/bench" 2>&1 &&
    grep -q "^64x48 .* static" "$T/bench" && grep -q "^64x48 .* animated" "$T/bench" && ok ||
    bad "bench: $(cat "$T/bench")"
# (Mesa's driver leaks at exit, unloaded before LeakSanitizer looks: as for
# test_gl and test_view, only memory errors are checked on this run)
if ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 "$BIN" bench --backend gl --size 64x48 --frames 2 > "$T/bench" 2>&1
then
    grep -q "^64x48 .* plain" "$T/bench" && grep -q "effect over the plain draw: 64x48 animated / plain [0-9]" "$T/bench" &&
        ok || bad "bench --backend gl: $(cat "$T/bench")"
    # the device it ran on, named by the driver, in the table and the JSON
    grep -q "^displace bench: gl backend ([^)]..*), grid" "$T/bench" && ok || bad "bench --backend gl, no device: $(head -1 "$T/bench")"
    ASAN_OPTIONS=detect_leaks=0 "$BIN" bench --backend gl --size 64x48 --frames 2 --json > "$T/bench.json" 2>&1 &&
        grep -q '"backend": "gl", "device": "[^"][^"]*", "size": "64x48"' "$T/bench.json" && ok ||
        bad "bench --backend gl --json, no device: $(head -2 "$T/bench.json")"
elif [ -n "${DSP_REQUIRE_GL:-}" ]; then
    bad "bench --backend gl: $(cat "$T/bench")"
fi

# Usage errors: flags and values.
expect 2 --bogus
expect 2 --fov
expect 2 extra-argument
for v in nan inf -inf 0 180 -5 abc 1e999 "" 60x 1e-38 1e-30 0.0009; do expect 2 --fov "$v"; done
expect 2 --strength nan
expect 2 --strength 1e30
expect 2 --midlevel inf
expect 2 --material 1,2
expect 2 --material 1,2,3,4
expect 2 --material 1,nan,3
expect 2 --fresnel 0,1,0
expect 2 --fresnel 0,1,-1
expect 2 --fresnel 0,1
expect 2 --near 0
expect 2 --near -1
expect 2 --far 0.05
expect 2 --near 1 --far 1
expect 2 --far -3
expect 2 --size 0x10
expect 2 --size 20000x10
expect 2 --size 10
expect 2 --size -64x48
expect 2 --grid 1x1
expect 2 --grid 1x100
expect 2 --grid 5000x5000
expect 2 --eye 0,0,0 --target 0,0,0
expect 2 --eye 0,5,0 --up 0,1,0
expect 2 --up 0,0,0
expect 2 --cutoff 2
expect 2 --cutoff -0.1
expect 2 --threads 0
expect 2 --threads many
expect 2 --time nan
expect 2 --rotate 1,2
expect 2 --env-yaw inf
expect 2 --background 1,2
expect 2 --eye 1e30,0,0

# Failures: files.
printf 'hello, not an image\n' > "$T/text.png"
printf '\211PNG\r\n\032\n\000\000\000\rIHDR\000\000\000\000\000\000\000\020\010\000\000\000\000\000\000\000\000' > "$T/zero.png"
printf '\211PNG\r\n\032\n\000\000\000\rIHDR\000\000N\040\000\000\000\020\010\000\000\000\000\000\000\000\000' > "$T/huge.png"
: > "$T/empty.png"
expect 1 --height /nonexistent/height.png
expect 1 --logo "$T"
expect 1 --env "$T/text.png"
expect 1 --height "$T/empty.png"
expect 1 --height "$T/zero.png"
expect 1 --height "$T/huge.png"
printf '\211PNG\r\n\032\n\000\000\000\rIHDR\000\000\013\270\000\000\013\270\010\000\000\000\000\000\000\000\000' > "$T/3000.png"
expect 1 --height "$T/3000.png" --max-memory 32   # a height map: 4 bytes a pixel, 36 MB
grep -q "memory limit" "$T/stderr" && ok || bad "--max-memory refusal does not say so: $(cat "$T/stderr")"
expect 2 --max-memory 1
# Scene files: the keys are the flags; later flags override them; paths are
# relative to the file; another command's keys are skipped; errors name the
# file and the key.
mkdir -p "$T/sc"
"$BIN" render --size 64x48 -o "$T/sc/h.png" 2> /dev/null
cat > "$T/sc/a.json" <<'JSON'
{"strength": 0.2, "time": 1.3, "size": "80x60", "eye": [1, 0.5, 1.2], "background": "env", "height": "h.png",
 "pause": true, "base": 2, "max-error": 0.01}
JSON
status 0 render --scene "$T/sc/a.json" -o "$T/sc1.png"
status 0 render --strength 0.2 --time 1.3 --size 80x60 --eye 1,0.5,1.2 --background env --height "$T/sc/h.png" -o "$T/sc2.png"
cmp -s "$T/sc1.png" "$T/sc2.png" && ok || bad "render --scene differs from the same flags"
status 0 render --scene "$T/sc/a.json" --strength 0.05 -o "$T/sc3.png"
status 0 render --strength 0.05 --time 1.3 --size 80x60 --eye 1,0.5,1.2 --background env --height "$T/sc/h.png" -o "$T/sc4.png"
cmp -s "$T/sc3.png" "$T/sc4.png" && ! cmp -s "$T/sc1.png" "$T/sc3.png" && ok || bad "a flag after --scene does not override it"
status 0 bake --scene "$T/sc/a.json" -q -o "$T/sc.ply"
for case in '{"strenght": 1}|unknown key "strenght"' '{"strength": "x"}|strength: expected a finite number' \
            '{"fade": 1}|fade: expected true or false' '{"eye": [1, "a", 2]}|eye: expected an array of numbers' \
            '{"strength": 0.1,}|not valid JSON' '[1, 2]|not a JSON object' '{"scene": "b.json"}|unknown key "scene"' \
            '{"grid": "2x1"}|grid: expected NXxNY'; do
    printf '%s\n' "${case%%|*}" > "$T/sc/bad.json"
    expect 2 --scene "$T/sc/bad.json"
    grep -q "bad.json: .*${case#*|}" "$T/stderr" && ok || bad "scene ${case%%|*}: $(cat "$T/stderr")"
done
mkfifo "$T/sc/fifo.json"
expect 1 --scene "$T/sc/fifo.json"
# Every render key on its own: {"KEY": V} renders what --KEY V renders, and
# V changes the frame (a loader that skipped a key would give the default).
"$BIN" render --size 48x32 -o "$T/sc/default.png"
for kv in "strength 0.3" "midlevel 0.5" "material 0.2,0.5,1" "fresnel 0.3,0.5,1" "cutoff 0.6" "eye 1,1,2" \
          "target 0.2,0,0" "up 1,1,0" "fov 40" "near 1.7" "far 1.9" "time 2" "rotate 10,20,30" "env-yaw 90" \
          "samples 4" "size 40x30" "grid 9x9" "background 1,0,0" "env-yaw 45" "pulse 90" "start 0.5" \
          "height $T/sc/h.png" "logo $T/sc/h.png" "env $T/sc/h.png"; do
    set -- $kv
    case $2 in *,*) json="[$2]" ;; *[!0-9.]*) json="\"$2\"" ;; *) json=$2 ;; esac
    printf '{"size": "48x32", "%s": %s}\n' "$1" "$json" > "$T/sc/one.json"
    "$BIN" render --scene "$T/sc/one.json" -o "$T/sc/key.png" 2> "$T/stderr" &&
        "$BIN" render --size 48x32 --"$1" "$2" -o "$T/sc/flag.png" 2>> "$T/stderr"
    check 'cmp -s "$T/sc/key.png" "$T/sc/flag.png" && ! cmp -s "$T/sc/key.png" "$T/sc/default.png"' \
          "scene key $1 = $json: not the flag's frame, or the default's: $(cat "$T/stderr")"
done

# A signal during a long render (12000x8000, its PNG encoding takes
# seconds): the temporary file removed, one line, 128 + the signal.
for sig in TERM:143 HUP:129; do   # (INT: ignored in a background job of sh)
    "$BIN" render --size 12000x8000 -o "$T/big.png" 2> "$T/sigerr" &
    pid=$!
    sleep 1.5
    kill -"${sig%:*}" $pid
    wait $pid
    rc=$?
    left=$(ls "$T" | grep "big.png" || true)
    [ "$rc" -eq "${sig#*:}" ] && [ -z "$left" ] && [ "$(wc -l < "$T/sigerr")" -eq 1 ] && ok ||
        bad "SIG${sig%:*} during render: exit $rc, left: $left, $(cat "$T/sigerr")"
done

# Output formats by extension (their contents: test_outputs).
status 0 render --size 64x48 -o "$T/f.exr"
[ "$(od -An -tx1 -N4 "$T/f.exr" | tr -d ' ')" = 762f3101 ] && ok || bad "f.exr is not OpenEXR"
status 0 render --size 64x48 --quality 80 -o "$T/f.jpg"
[ "$(od -An -tx1 -N2 "$T/f.jpg" | tr -d ' ')" = ffd8 ] && ok || bad "f.jpg is not JPEG"
status 0 render --size 64x48 --depth 16 -o "$T/f16.png"
[ "$(od -An -tu1 -j24 -N1 "$T/f16.png" | tr -d ' ')" = 16 ] && ok || bad "--depth 16 did not write 16 bits"
for args in "-o $T/f.bmp" "-o $T/f.PNG.txt" "--depth 16 -o $T/g.jpg" "--quality 50 -o $T/g.png" "--depth 12 -o $T/g.png" \
            "--quality 0 -o $T/g.jpg"; do
    status 2 render --size 64x48 $args
    [ ! -e "$T/f.bmp" ] && [ ! -e "$T/g.jpg" ] && [ ! -e "$T/g.png" ] && [ "$(wc -l < "$T/stderr")" -eq 1 ] && ok ||
        bad "render $args: $(cat "$T/stderr")"
done
expect 2 --samples 2
expect 2 --samples 0
expect 2 --samples 25
expect 2 --samples x
expect 2 --samples 16 --size 8192x64
grep -q "samples: 16 of a 8192x64 image make it 32768x256, over 16384 a side" "$T/stderr" && ok ||
    bad "--samples over the size limit: $(cat "$T/stderr")"
# The budget is the process's total: four inputs of 1 GB decoded each (a
# 70 KB file) pass one by one under 1100 MB, not together (4.2 GB before).
# Peak RSS stays under the budget plus the slack of cli/options.c.
"$MAKE_PNG" 16384 4096 "$T/wide.png" || bad "make_png"
if [ "$SANITIZED" = 1 ]; then
    echo "test_cli: the --max-memory total is checked in the Release build (not under ASan)"
else
    echo keep > "$T/out.png"
    res=$("$PEAK_RSS" "$BIN" render --size 64x48 --threads 2 --height "$T/wide.png" --logo "$T/wide.png" --env "$T/wide.png" \
          --background "$T/wide.png" --max-memory 1100 -o "$T/out.png" 2> "$T/stderr" | tail -1)
    set -- $res
    [ "$(cat "$T/out.png")" = keep ] && [ "$(wc -l < "$T/stderr")" -eq 1 ] && grep -q "memory" "$T/stderr" &&
        ok || bad "four 1 GB inputs under --max-memory 1100: $(cat "$T/stderr")"
    [ "${1:-0}" -gt 0 ] && [ "$1" -le $(((1100 + 48 + 8 * 4) * 1024)) ] && ok ||
        bad "four 1 GB inputs under --max-memory 1100: peak RSS ${1:-?} KiB"
    # The process's data limit is exactly the budget plus the slack the
    # README states: 48 MB, and 8 MB for each of the threads (2 workers,
    # the main thread, the bake's helper: 4 here).
    "$BIN" animate --size 64x48 --fps 30 --duration 60 --threads 2 --max-memory 300 -o "$T/lim/%04d.png" 2>/dev/null &
    pid=$!
    n=0; while [ ! -e "$T/lim/0002.png" ] && [ $n -lt 100 ]; do sleep 0.05; n=$((n + 1)); done
    limit=$(awk '/Max data size/ { print $4 }' /proc/$pid/limits)
    kill $pid; wait $pid 2>/dev/null
    check '[ "$limit" = $(((300 + 48 + 8 * 4) * 1024 * 1024)) ]' "--max-memory 300: data limit $limit bytes"
    # Each class of big allocation under a small total: exit CODE, one line
    # when it fails, peak RSS within the budget and its slack.
    budget() {
        code=$1; mb=$2; shift 2
        res=$("$PEAK_RSS" "$BIN" "$@" --threads 2 --max-memory "$mb" 2> "$T/stderr" | tail -1)
        rc=$?
        set -- $res
        if [ "${1:-0}" -le 0 ] || [ "$1" -gt $(((mb + 48 + 8 * 4) * 1024)) ]; then bad "under $mb MB: peak RSS ${1:-?} KiB"
        elif [ "$code" -ne 0 ] && { ! grep -q "memory" "$T/stderr" || [ "$(wc -l < "$T/stderr")" -ne 1 ]; }; then
            bad "under $mb MB: $(cat "$T/stderr")"
        else ok; fi
    }
    printf '\111\111\052\000\010\000\000\000\012\000\000\001\003\000\001\000\000\000\020\000\000\000\001\001\003\000\001\000\000\000\020\000\000\000\002\001\003\000\001\000\000\000\010\000\000\000\003\001\003\000\001\000\000\000\001\000\000\000\006\001\003\000\001\000\000\000\001\000\000\000\025\001\003\000\001\000\000\000\001\000\000\000\102\001\004\000\001\000\000\000\000\000\001\000\103\001\004\000\001\000\000\000\000\000\001\000\104\001\004\000\001\000\000\000\310\000\000\000\105\001\004\000\001\000\000\000\001\000\000\000\000\000\000\000' > "$T/tile.tif"
    head -c 80 /dev/zero >> "$T/tile.tif"    # a 16x16 TIFF of one 65536x65536 tile: a 4 GiB buffer
    budget 1 64 render --size 64x48 --height "$T/tile.tif" -o "$T/b.png"
    budget 1 16 render --size 64x48 --grid 4096x4096 -o "$T/b.png"
    budget 1 100 render --size 16384x16384 -o "$T/b.png"
    budget 1 100 render --size 2000x2000 --samples 9 -o "$T/b.png"
    printf 'v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 1\nvt 1 1\nvt 1 0\nvt 0 0\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n' > "$T/g.obj"
    budget 0 64 render --size 64x48 --mesh "$T/g.obj" --subdiv 8 -o "$T/b.png"
    budget 0 100 bake --grid 4096x4096 --max-triangles 1000 -q -o "$T/b.ply"
    # ... while a normal run fits a small budget, and ffmpeg is not held to it.
    status 0 render --size 64x48 --max-memory 16 -o "$T/small.png"
    if command -v ffmpeg > /dev/null; then
        status 0 animate --size 64x48 --duration 0.2 --max-memory 16 -q -o "$T/small.mp4"
    else
        bad "ffmpeg not found"
    fi
fi
expect 1 --background "$T/missing.png"
if [ -d "$DATA" ]; then
    head -c 20000 "$DATA/decal-ferris.png" > "$T/cut.png"
    head -c 60000 "$DATA/disp-bricks102-ambientcg.jpg" > "$T/cut.jpg"
    head -c 300000 "$DATA/env-dresden-square-1k.hdr" > "$T/cut.hdr"
    expect 1 --logo "$T/cut.png"
    expect 1 --height "$T/cut.jpg"
    expect 1 --env "$T/cut.hdr"
    # A valid file of the wrong shape still renders: e.g. a JPEG logo.
    "$BIN" render --size 64x48 --logo "$DATA/disp-bricks102-ambientcg.jpg" -o "$T/ok.png" 2> "$T/stderr" && ok ||
        bad "JPEG logo: $(cat "$T/stderr")"
else
    bad "$DATA not found: the truncated-file cases need ../shared/data"
fi

# Unwritable outputs: exit 1, nothing left behind.
mkdir "$T/dir.out.png"
for out in /nonexistent/dir/x.png /proc/x.png "$T/dir.out.png"; do
    "$BIN" render --size 32x32 -o "$out" 2> "$T/stderr"
    rc=$?
    [ "$rc" -eq 1 ] && [ "$(wc -l < "$T/stderr")" -eq 1 ] && ok || bad "-o $out -> exit $rc: $(cat "$T/stderr")"
done
chmod 500 "$T" 2>/dev/null
if [ "$(id -u)" != 0 ]; then
    "$BIN" render --size 32x32 -o "$T/ro.png" 2> /dev/null
    [ $? -eq 1 ] && ok || bad "read-only folder"
fi
chmod 700 "$T"

# Only regular files are read: a FIFO or a directory is refused at once
# (timeout 20 would end a read that blocks) with one line naming what it is.
mkfifo "$T/fifo.png" "$T/fifo.obj"
mkdir "$T/dir.png"
for args in "--height $T/fifo.png" "--logo $T/fifo.png" "--env $T/fifo.png" "--background $T/fifo.png" \
            "--mesh $T/fifo.obj" "--height $T/dir.png" "--pulse-audio $T/fifo.png"; do
    timeout 20 "$BIN" render --size 32x32 $args -o "$T/x.png" 2> "$T/stderr"
    rc=$?
    check '[ "$rc" -eq 1 ] && [ "$(wc -l < "$T/stderr")" -eq 1 ] && grep -q "FIFO\|directory" "$T/stderr"' \
        "render $args -> exit $rc: $(cat "$T/stderr")"
done

# Meshes are read only under the names of the formats we check: a file
# assimp would otherwise read by its content (our committed PLY crash, under
# other names) is refused before it sees it.
REG=$(dirname "$0")/../fuzz/regressions
for name in model.txt noext x.ply.bak x.ase x.off; do
    cp "$REG/ply/ply-crash-1fc9bb4e9ab53cb231554ce2b07abd39a0826a69" "$T/$name"
    "$BIN" bake --mesh "$T/$name" -o "$T/x.ply" 2> "$T/stderr"
    rc=$?
    check '[ "$rc" -eq 1 ] && [ "$(wc -l < "$T/stderr")" -eq 1 ] && grep -q "not a mesh displace reads" "$T/stderr"' \
        "mesh named $name -> exit $rc: $(cat "$T/stderr")"
done
# A TIFF tile far larger than its image is refused before it is allocated
# (the fuzzers' 576-byte file asked for 3 GB; it was refused only later, as
# corrupt data).
expect 1 --height "$REG/tiff/tiff-oom-4277d98ad54a5ccbc4c56fa0006cbd7291a89352"
grep -q "corrupt TIFF: a tile of 3221224832 bytes for an image of" "$T/stderr" && ok ||
    bad "a TIFF tile of 3 GB: $(cat "$T/stderr")"
# glTF numbers are integers: a fractional accessor count is refused (it read
# past the buffer); so is a buffer that is not a regular file.
CORPUS=$(dirname "$0")/../fuzz/corpus/gltf/tri.gltf
sed 's/"count":3,"type":"SCALAR"/"count":3.5,"type":"SCALAR"/' "$CORPUS" > "$T/frac.gltf"
grep -q '3.5' "$T/frac.gltf" || bad "frac.gltf not made"
sed 's|"uri":"data:[^"]*"|"uri":"fifo.bin"|' "$CORPUS" > "$T/fifobuf.gltf"
mkfifo "$T/fifo.bin"
# Node trees: a node twice the child of one parent (instances multiply: 10
# levels of 10 make 10^10 copies of a mesh) and a loop back to a root.
sed 's|"nodes":\[{"mesh":0,"translation":\[0,0,1\]}\]|"nodes":[{"children":[1,1]},{"mesh":0}]|' "$CORPUS" > "$T/dag.gltf"
sed 's|"nodes":\[{"mesh":0,"translation":\[0,0,1\]}\]|"nodes":[{"children":[1]},{"children":[0],"mesh":0}]|' "$CORPUS" > "$T/loop.gltf"
grep -q '"children":\[1,1\]' "$T/dag.gltf" && grep -q '"children":\[0\]' "$T/loop.gltf" || bad "node test files not made"
# 60,000 nodes instancing one mesh: within the tree rule, over a 16 MB budget.
awk 'BEGIN { n = 60000; printf "[{\"children\":["; for (i = 1; i <= n; i++) printf "%s%d", (i > 1 ? "," : ""), i;
             printf "]}"; for (i = 1; i <= n; i++) printf ",{\"mesh\":0}"; printf "]" }' > "$T/nodes.json"
{ sed 's|"nodes":\[{"mesh":0,"translation":\[0,0,1\]}\].*||' "$CORPUS" | tr -d '\n'; printf '"nodes":'
  cat "$T/nodes.json"; sed 's|.*"nodes":\[{"mesh":0,"translation":\[0,0,1\]}\]||' "$CORPUS"; } > "$T/many.gltf"
"$BIN" bake --mesh "$T/many.gltf" --max-memory 16 -o "$T/x.ply" 2> "$T/stderr"
check '[ $? -eq 1 ] && grep -q "memory budget" "$T/stderr" && [ ! -e "$T/x.ply" ]' "60,000 instances in 16 MB: $(cat "$T/stderr")"
for g in frac fifobuf dag loop; do
    timeout 20 "$BIN" bake --mesh "$T/$g.gltf" -o "$T/x.ply" 2> "$T/stderr"
    rc=$?
    check '[ "$rc" -eq 1 ] && [ "$(wc -l < "$T/stderr")" -eq 1 ] && [ ! -e "$T/x.ply" ]' "$g.gltf -> exit $rc: $(cat "$T/stderr")"
done

# Outputs that must never hurt: a device is written straight, never renamed
# over (a link to /dev/null stays one; /dev/full says why it failed); an
# output that is an input is refused; an existing output keeps its mode.
ln -s /dev/null "$T/null.png"
ln -s /dev/full "$T/full.png"
"$BIN" render --size 32x32 -o "$T/null.png" 2> "$T/stderr"
check '[ $? -eq 0 ] && [ -L "$T/null.png" ] && [ "$(readlink "$T/null.png")" = /dev/null ]' "-o link to /dev/null: $(cat "$T/stderr")"
"$BIN" render --size 32x32 -o "$T/full.png" 2> "$T/stderr"
check '[ $? -eq 1 ] && [ -L "$T/full.png" ] && grep -q "No space left" "$T/stderr" && [ "$(wc -l < "$T/stderr")" -eq 1 ]' \
    "-o link to /dev/full: $(cat "$T/stderr")"
"$BIN" render --size 40x30 -o "$T/in.png" > /dev/null
cp "$T/in.png" "$T/in.copy"
for flag in --height --logo --env --background; do
    "$BIN" render --size 32x32 $flag "$T/in.png" -o "$T/in.png" 2> "$T/stderr"
    check '[ $? -eq 2 ] && cmp -s "$T/in.png" "$T/in.copy" && grep -q "is the $flag input" "$T/stderr"' \
        "$flag X -o X: $(cat "$T/stderr")"
done
chmod 640 "$T/in.png"
"$BIN" render --size 32x32 -o "$T/in.png" 2> "$T/stderr"
check '[ "$(stat -c %a "$T/in.png")" = 640 ]' "an existing output lost its mode: $(stat -c %a "$T/in.png")"

# Conventions: --flag=value is --flag value; -o - is stdout; an output name
# that is not .png is refused (it would hold PNG bytes); help CMD.
"$BIN" render --size=40x30 --time=0.5 --output="$T/eq.png" && "$BIN" render --size 40x30 --time 0.5 -o "$T/sp.png" &&
    cmp -s "$T/eq.png" "$T/sp.png" && ok || bad "--flag=value differs from --flag value"
"$BIN" render --size 40x30 --time 0.5 -o - > "$T/stdout.png" && cmp -s "$T/stdout.png" "$T/sp.png" && ok || bad "-o - is not the PNG on stdout"
[ ! -e "$T/-" ] && ok || bad "-o - made a file named -"
expect 2 --fade=1
"$BIN" render --size 32x32 -o "$T/x.tga" 2> "$T/stderr"
check '[ $? -eq 2 ] && [ ! -e "$T/x.tga" ] && grep -q ".png, .jpg, .jpeg or .exr" "$T/stderr"' "-o x.tga: $(cat "$T/stderr")"
for c in render animate view bake bench; do
    "$BIN" help $c > "$T/h1" && "$BIN" $c --help > "$T/h2" && cmp -s "$T/h1" "$T/h2" && grep -q -- "--help" "$T/h1" && ok ||
        bad "displace help $c"
done
"$BIN" help nosuch 2> /dev/null; [ $? -eq 2 ] && ok || bad "help of an unknown command"

# A 1x1 height map: the error names the file.
"$BIN" render --size 1x1 -o "$T/1x1.png" && expect 2 --height "$T/1x1.png"
grep -q "1x1.png" "$T/stderr" && ok || bad "1x1 map: $(cat "$T/stderr")"
"$BIN" render --size 32x32 --height "$T/1x1.png" --grid 4x4 -o "$T/g4.png" && ok || bad "1x1 map with --grid 4x4"

# One table: every flag the parser takes for a command (what the shell
# completion offers, `displace __flags CMD`) is in that command's help and
# in its man page, made from the help; the completion completes from it.
SRC=$(dirname "$0")/..
MAN=$(dirname "$BIN")/man
for c in render animate view bake bench; do
    "$BIN" $c --help > "$T/help"
    missing=""
    for f in $("$BIN" __flags $c); do
        grep -q -- "$f" "$T/help" || missing="$missing $f(help)"
        grep -q -- "$(echo "$f" | sed 's/-/\\-/g')\|$f" "$MAN/displace-$c.1" || missing="$missing $f(man)"
    done
    check '[ -z "$missing" ]' "$c: flags missing:$missing"
done
got=$(bash -c ". '$SRC/scripts/displace.bash'; COMP_WORDS=('$BIN' render --stre); COMP_CWORD=2; _displace; echo \${COMPREPLY[*]}")
check '[ "$got" = "--strength" ]' "completion of render --stre: '$got'"
got=$(bash -c ". '$SRC/scripts/displace.bash'; COMP_WORDS=('$BIN' ba); COMP_CWORD=1; _displace; echo \${COMPREPLY[*]}")
check '[ "$got" = "bake" ]' "completion of ba: '$got'"

# A good render: a PNG of the asked size, signature and IHDR.
"$BIN" render --size 96x40 -o "$T/good.png" && ok || bad "good render failed"
sig=$(od -An -tx1 -N24 "$T/good.png" | tr -d ' \n')
[ "$sig" = "89504e470d0a1a0a0000000d494844520000006000000028" ] && ok || bad "PNG header $sig"

finish test_cli
