#!/bin/sh
# terrain_bench.sh [BUILD] - the lean-mesh benchmark of `displace bake`: for
# the two height maps of ../shared/data, bounds E in {0.001, 0.003, 0.01,
# 0.03} and budgets N in {10k, 50k, 200k} triangles, prints triangles, the
# error the baker measured (max vertical distance at every grid vertex, in
# the 0..1 height unit), CPU and wall seconds and peak RSS. When hmm is on
# PATH, the same settings through it, in the same run (its triangles and
# CPU time; its error is left to an outside checker).
set -eu
BUILD=${1:-build}
BIN=$BUILD/displace
RSS=$BUILD/tests/peak_rss
DATA=$(dirname "$0")/../../shared/data
for f in "$BIN" "$RSS"; do [ -x "$f" ] || { echo "terrain_bench: $f not built (make build)" >&2; exit 1; }; done
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
HMM=$(command -v hmm || true)
printf '%-34s %-10s %10s %10s %7s %7s %8s' map setting triangles error cpu_s wall_s rss_MB
[ -n "$HMM" ] && printf ' | %12s %7s %7s' hmm_tris hmm_cpu hmm_rss
echo
for map in height-earth-gebco-16bit.png height-rock05-polyhaven-8bit.png; do
    for setting in "-e 0.001" "-e 0.003" "-e 0.01" "-e 0.03" "-t 10000" "-t 50000" "-t 200000"; do
        set -- $setting
        flag=--max-error; [ "$1" = -t ] && flag=--max-triangles
        res=$("$RSS" "$BIN" bake -q --height "$DATA/$map" "$flag" "$2" -o "$OUT/m.ply")
        tris=$(echo "$res" | head -1 | sed 's/.* \([0-9]*\) triangles.*/\1/')
        err=$(echo "$res" | head -1 | sed 's/.*max error \([0-9.e-]*\).*/\1/')
        set -- $(echo "$res" | tail -1)
        printf '%-34s %-10s %10s %10s %7s %7s %8d' "$map" "$setting" "$tris" "$err" "$3" "$2" $(($1 / 1024))
        if [ -n "$HMM" ]; then
            set -- $setting
            rm -f "$OUT/h.stl"
            h=$("$RSS" "$HMM" "$DATA/$map" "$OUT/h.stl" "$1" "$2" -z 1 -q 2>/dev/null | tail -1) || h="0 0 -"
            set -- $h
            htris=$((($(stat -c %s "$OUT/h.stl" 2>/dev/null || echo 84) - 84) / 50))
            printf ' | %12s %7s %7d' "$htris" "$3" $(($1 / 1024))
        fi
        echo
    done
done
