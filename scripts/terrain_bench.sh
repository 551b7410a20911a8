#!/bin/sh
# terrain_bench.sh [BUILD] - the lean-mesh benchmark of `displace bake`: for
# the two height maps of ../shared/data, bounds E in {0.001, 0.003, 0.01,
# 0.03} and budgets N in {10k, 50k, 200k} triangles, and the GEBCO map
# upscaled (bilinear, gdal_translate) to 4000^2 and 8192^2, prints triangles,
# the error the baker measured (max vertical distance at every grid vertex,
# in the 0..1 height unit), CPU and wall seconds and peak RSS, each the
# lowest of 3 runs. When hmm is on PATH, the same settings through it, in
# the same run, interleaved (its triangles, lowest CPU and RSS of 3; its
# error is left to an outside checker).
set -eu
BUILD=${1:-build}
BIN=$BUILD/displace
RSS=$BUILD/tests/peak_rss
DATA=$(dirname "$0")/../../shared/data
RUNS=3
for f in "$BIN" "$RSS"; do [ -x "$f" ] || { echo "terrain_bench: $f not built (make build)" >&2; exit 1; }; done
command -v gdal_translate >/dev/null || { echo "terrain_bench: gdal_translate not found (scripts/deps.sh)" >&2; exit 1; }
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
HMM=$(command -v hmm || true)
GEBCO=$DATA/height-earth-gebco-16bit.png
for n in 4000 8192; do
    gdal_translate -q -of PNG -ot UInt16 -outsize $n $n -r bilinear "$GEBCO" "$OUT/gebco-$n.png"
done

# lowest KEY: "rss wall cpu" lines on stdin -> the lowest of each column
lowest() { awk 'NR == 1 || $1 < r { r = $1 } NR == 1 || $2 < w { w = $2 } NR == 1 || $3 < c { c = $3 }
                END { printf "%d %.3f %.3f\n", r, w, c }'; }

printf '%-34s %-10s %10s %10s %7s %7s %8s' map setting triangles error cpu_s wall_s rss_MB
[ -n "$HMM" ] && printf ' | %12s %7s %7s' hmm_tris hmm_cpu hmm_rss
echo
row() {  # row FILE NAME FLAG VALUE
    file=$1 name=$2 flag=$3 value=$4
    : > "$OUT/ours" ; : > "$OUT/hmm"
    for i in $(seq $RUNS); do
        res=$("$RSS" "$BIN" bake -q --height "$file" "$flag" "$value" -o "$OUT/m.ply")
        echo "$res" | head -1 > "$OUT/summary"
        echo "$res" | tail -1 >> "$OUT/ours"
        if [ -n "$HMM" ]; then
            hf=-e; [ "$flag" = --max-triangles ] && hf=-t
            rm -f "$OUT/h.stl"
            "$RSS" "$HMM" "$file" "$OUT/h.stl" "$hf" "$value" -z 1 -q 2>/dev/null | tail -1 >> "$OUT/hmm" || echo "0 0 0" >> "$OUT/hmm"
        fi
    done
    tris=$(sed 's/.* \([0-9]*\) triangles.*/\1/' "$OUT/summary")
    err=$(sed 's/.*max error \([0-9.e-]*\).*/\1/' "$OUT/summary")
    set -- $(lowest < "$OUT/ours")
    printf '%-34s %-10s %10s %10s %7s %7s %8d' "$name" "$flag $value" "$tris" "$err" "$3" "$2" $(($1 / 1024))
    if [ -n "$HMM" ]; then
        htris=$((($(stat -c %s "$OUT/h.stl" 2>/dev/null || echo 84) - 84) / 50))
        set -- $(lowest < "$OUT/hmm")
        printf ' | %12s %7s %7d' "$htris" "$3" $(($1 / 1024))
    fi
    echo
}
for map in height-earth-gebco-16bit.png height-rock05-polyhaven-8bit.png; do
    for e in 0.001 0.003 0.01 0.03; do row "$DATA/$map" "$map" --max-error $e; done
    for n in 10000 50000 200000; do row "$DATA/$map" "$map" --max-triangles $n; done
done
row "$OUT/gebco-4000.png" "gebco upscaled 4000^2" --max-error 0.001
row "$OUT/gebco-4000.png" "gebco upscaled 4000^2" --max-error 0.01
row "$OUT/gebco-8192.png" "gebco upscaled 8192^2" --max-error 0.01
