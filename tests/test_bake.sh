#!/bin/sh
# test_bake.sh DISPLACE PEAK_RSS DATA - `displace bake` end to end: a streamed
# 4096x4096 grid (33.5 M triangles) to binary PLY and STL within 256 MB of
# resident memory, with the exact file sizes of those formats; the CLI's
# mesh path and its errors.
set -u
BIN=$1
RSS=$2
DATA=$3
[ -f "$DATA/height-earth-gebco-16bit.png" ] || { echo "test_bake: $DATA/height-earth-gebco-16bit.png missing" >&2; exit 1; }
. "$(dirname "$0")/lib.sh"

for ext in ply stl; do
    out=$("$RSS" "$BIN" bake -q --grid 4096x4096 --strength 0.1 -o "$T/big.$ext" | tail -1)
    rc=$?
    kib=$(echo "$out" | cut -d' ' -f1)
    secs=$(echo "$out" | cut -d' ' -f2)
    check '[ "$rc" -eq 0 ]' "4096x4096 $ext bake failed"
    check '[ "$kib" -lt 262144 ]' "4096x4096 $ext bake peaked at $kib KiB (bound 262144)"
    size=$(stat -c %s "$T/big.$ext")
    if [ "$ext" = ply ]; then
        header=$(head -c 400 "$T/big.ply" | awk '/end_header/ { print NR; exit }')
        hbytes=$(head -n "$header" "$T/big.ply" | wc -c)
        want=$((hbytes + 4096 * 4096 * 32 + 2 * 4095 * 4095 * 13))
    else
        want=$((84 + 2 * 4095 * 4095 * 50))
    fi
    check '[ "$size" -eq "$want" ]' "$ext size $size, want $want"
    echo "bake 4096x4096 -> $ext: $kib KiB peak, ${secs}s, $(awk "BEGIN { printf \"%.1f\", 2 * 4095 * 4095 / $secs / 1e6 }") M triangles/s"
    rm -f "$T/big.$ext"
done

# Errors that name their cause: PLY with CRLF line ends is read; a value
# out of range is not called a truncation; --base and --material name their
# range.
printf 'ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\nproperty float s\r\nproperty float t\r\nelement face 1\r\nproperty list uchar int vertex_indices\r\nend_header\r\n0 0 0 0 0\r\n1 0 0 1 0\r\n0 1 0 0 1\r\n3 0 1 2\r\n' > "$T/crlf.ply"
out=$("$BIN" bake --mesh "$T/crlf.ply" -o "$T/crlf.obj" 2>&1)
check '[ $? -eq 0 ] && echo "$out" | grep -q "1 triangles"' "CRLF PLY: $out"
sed 's/^1 0 0 1 0/3e38 0 0 1 0/' "$T/crlf.ply" > "$T/big.ply"
"$BIN" bake --mesh "$T/big.ply" -o "$T/x.obj" 2> "$T/err"
check '[ $? -eq 1 ] && grep -q "within" "$T/err" && ! grep -q truncated "$T/err"' "PLY 3e38: $(cat "$T/err")"
"$BIN" bake --base 1e7 -o "$T/x.ply" 2> "$T/err"
check '[ $? -eq 2 ] && grep -q "1e6" "$T/err"' "--base 1e7: $(cat "$T/err")"
"$BIN" render --material 1e7,0,0 -o "$T/x.png" 2> "$T/err"
check '[ $? -eq 2 ] && grep -q "1e6" "$T/err"' "--material 1e7: $(cat "$T/err")"

# SIGTERM and SIGHUP during a long bake: the temporary file is removed, one
# line says so, the status is 128 + the signal.
for sig in TERM:143 HUP:129; do
    rm -f "$T"/sig.ply*
    "$BIN" bake -q --grid 4096x4096 -o "$T/sig.ply" 2> "$T/err" &
    pid=$!
    n=0
    while ! ls "$T" | grep -q 'sig.ply.tmp' && [ $n -lt 100 ]; do sleep 0.05; n=$((n + 1)); done
    kill -"${sig%:*}" $pid
    wait $pid
    rc=$?
    check '[ "$rc" -eq "${sig#*:}" ] && [ -z "$(ls "$T" | grep sig.ply)" ] && [ "$(wc -l < "$T/err")" -eq 1 ]' \
        "SIG${sig%:*} during a bake: exit $rc, left $(ls "$T" | grep sig.ply), said $(cat "$T/err")"
done

# Meshes through the CLI.
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n' > "$T/tri.obj"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' > "$T/nouv.obj"
out=$("$BIN" bake --mesh "$T/tri.obj" --subdiv 3 -o "$T/tri.glb")
check 'echo "$out" | grep -q "64 triangles"' "mesh bake: $out"
"$BIN" render --mesh "$T/tri.obj" --subdiv 2 --size 64x48 -o "$T/tri.png" 2> "$T/err"
check '[ $? -eq 0 ]' "render --mesh: $(cat "$T/err")"
"$BIN" bake --mesh "$T/nouv.obj" -o "$T/x.ply" 2> "$T/err"
check '[ $? -eq 1 ] && grep -q "uv" "$T/err" && [ ! -e "$T/x.ply" ]' "mesh without uv: $(cat "$T/err")"
"$BIN" render --mesh "$T/missing.obj" -o "$T/x.png" 2> "$T/err"
check '[ $? -eq 1 ] && [ "$(wc -l < "$T/err")" -eq 1 ]' "missing mesh: $(cat "$T/err")"
printf 'not a mesh at all' > "$T/junk.obj"
"$BIN" bake --mesh "$T/junk.obj" -o "$T/x.ply" 2> "$T/err"
check '[ $? -eq 1 ] && [ ! -e "$T/x.ply" ]' "junk mesh: $(cat "$T/err")"
for args in "--grid 1x1" "--grid 20000x2" "--subdiv 9" "--max-error 0" "--max-error 2" "--max-error 1" \
            "--max-error -0.1" "--max-error nan" "--max-triangles 1" "--max-vertices 3" "--base -1" \
            "--max-triangles 0" "--height-range 1,0" "-o $T/x.txt" "--mesh $T/tri.obj --base 1" \
            "--tile 0,0" "--tiles 2,2" "--tile 2,0 --tiles 2,2" "--tile 0,-1 --tiles 2,2" "--tile 0,0 --tiles 0,2" \
            "--tile 0,0 --tiles 300,2 --grid 100x100" "--tile 0,0 --tiles 2,2 --max-triangles 100" \
            "--tile 0,0 --tiles 2,2 --max-error 0.01 --max-vertices 100" "--mesh $T/tri.obj --tile 0,0 --tiles 2,2"; do
    rm -f "$T/x.ply"
    case $args in
        -o*) "$BIN" bake $args > /dev/null 2> "$T/err" ;;
        *) "$BIN" bake $args -o "$T/x.ply" > /dev/null 2> "$T/err" ;;
    esac
    rc=$?
    check '[ "$rc" -eq 2 ] && [ "$(wc -l < "$T/err")" -eq 1 ] && [ ! -e "$T/x.ply" ]' "bake $args -> $rc: $(cat "$T/err")"
done
rm -f "$T/x.ply"
"$BIN" bake --grid 8192x8192 --max-error 0.01 --max-memory 64 -o "$T/x.ply" 2> "$T/err"
check '[ $? -eq 1 ] && grep -q "memory" "$T/err" && [ "$(wc -l < "$T/err")" -eq 1 ] && [ ! -e "$T/x.ply" ]' \
    "simplifying an 8192^2 grid in 64 MB: $(cat "$T/err")"
# No output file ever holds an inf or a NaN: a displacement that overflows
# float is refused, nothing written, for every format.
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n' > "$T/small.obj"
for ext in obj ply stl glb; do
    "$BIN" bake --mesh "$T/small.obj" --strength 100 --midlevel -3e38 -o "$T/inf.$ext" > /dev/null 2> "$T/err"
    rc=$?
    check '[ "$rc" -ne 0 ] && grep -q "not finite" "$T/err" && [ ! -e "$T/inf.$ext" ]' "non-finite $ext bake -> $rc: $(cat "$T/err")"
done
# The triangulator's builds (portable, AVX2, AVX-512) give the same mesh, byte for byte.
"$BIN" bake -q --grid 700x500 --max-error 0.003 -o "$T/k1.ply" > /dev/null
DISPLACE_CPU=generic "$BIN" bake -q --grid 700x500 --max-error 0.003 -o "$T/k2.ply" > /dev/null
DISPLACE_CPU=avx2 "$BIN" bake -q --grid 700x500 --max-error 0.003 -o "$T/k3.ply" > /dev/null
check 'cmp -s "$T/k1.ply" "$T/k2.ply" && cmp -s "$T/k1.ply" "$T/k3.ply"' \
      "lean bakes differ between the kernel builds (this CPU's, portable, AVX2)"
out=$("$BIN" bake -q --grid 300x200 --max-error 0.002 --tile 1,0 --tiles 3,2 --base 0.1 -o "$T/tile.stl")
check '[ $? -eq 0 ] && echo "$out" | grep -q "max error"' "lean tile bake: $out"
"$BIN" bake --grid 5x5 -o "$T/g5.obj" > /dev/null            # 32 triangles: 2 M after 8 levels
"$BIN" bake --mesh "$T/g5.obj" --subdiv 8 --max-memory 16 -o "$T/x.ply" 2> "$T/err"
check '[ $? -eq 1 ] && grep -q "memory" "$T/err" && [ ! -e "$T/x.ply" ]' "subdivision over --max-memory: $(cat "$T/err")"
"$BIN" bake --grid 64x64 -o /nonexistent/x.stl 2> "$T/err"
check '[ $? -eq 1 ] && [ "$(wc -l < "$T/err")" -eq 1 ]' "unwritable bake output: $(cat "$T/err")"

# DEMs through the command line (files made by gdal_translate, gdal-bin):
# a georeferenced GeoTIFF bakes in its own coordinates by default, z in
# metres, a bound in metres, NAME.prj beside; and the refusals, one line each.
command -v gdal_translate > /dev/null || bad "gdal_translate not found (apt-get install gdal-bin)"
{ printf 'ncols 6\nnrows 4\nxllcorner 500000\nyllcorner 5000000\ncellsize 30\nNODATA_value -9999\n'
  printf '100 101 102 103 104 105\n110 -9999 112 113 114 140\n120 121 122 123 124 125\n130 131 132 133 250 135\n'; } > "$T/d.asc"
gdal_translate -q -ot Int16 -a_srs EPSG:32632 "$T/d.asc" "$T/d.tif" || bad "gdal_translate"
out=$("$BIN" bake --height "$T/d.tif" --max-error 2m -o "$T/d.obj" 2> "$T/err")
check '[ $? -eq 0 ] && echo "$out" | grep -q "max error .* m (measured)" && grep -q "UTM zone 32N" "$T/d.prj"' \
      "bake of a GeoTIFF --max-error 2m: $out $(cat "$T/err")"
check 'grep -q "^v 500015 5000105 100$" "$T/d.obj"' "the first pixel centre is not at (500015, 5000105, 100): $(grep -m1 "^v " "$T/d.obj")"
"$BIN" bake --height "$T/d.tif" --z-scale 2 -o "$T/dz.obj" > /dev/null 2> "$T/err"
check 'grep -q "^v 500015 5000105 200$" "$T/dz.obj"' "--z-scale 2: $(grep -m1 "^v " "$T/dz.obj") $(cat "$T/err")"
"$BIN" bake --height "$T/d.tif" --xy spec -o "$T/ds.obj" > /dev/null 2> "$T/err"
check 'grep -q "^v -1 1 " "$T/ds.obj" && [ ! -e "$T/ds.prj" ]' "--xy spec on a DEM: $(grep -m1 "^v " "$T/ds.obj")"
"$BIN" render --height "$T/d.tif" --size 32x24 -o "$T/d.png" 2> "$T/err"
check '[ $? -eq 0 ]' "render of a GeoTIFF: $(cat "$T/err")"
"$BIN" render --size 32x24 -o "$T/p.png" 2> /dev/null
gdal_translate -q -a_srs EPSG:4326 -a_ullr 6 46 7 45 "$T/d.asc" "$T/geo.tif"
gdal_translate -q -a_srs EPSG:2227 "$T/d.asc" "$T/feet.tif"
for case in "1 gdalwarp --height $T/geo.tif" "1 metres --height $T/feet.tif" "1 local --height /vsicurl/http://127.0.0.1:9/x.tif" \
            "1 local --height http://127.0.0.1:9/x.tif" "2 georeference --height $T/p.png --xy crs" \
            "2 metres --height $T/p.png --max-error 2m" "2 z-scale --height $T/p.png --z-scale 2" \
            "2 strength --height $T/d.tif --strength 0.3"; do
    set -- $case
    code=$1 why=$2; shift 2
    "$BIN" bake "$@" -o "$T/bad.obj" > /dev/null 2> "$T/err"
    rc=$?
    check '[ $rc -eq $code ] && [ "$(wc -l < "$T/err")" -eq 1 ] && grep -q "$why" "$T/err" && [ ! -e "$T/bad.obj" ]' \
          "bake $*: exit $rc, want $code and \"$why\": $(cat "$T/err")"
done

# GDAL's sidecars are inputs too: an ESRI grid's .prj is not replaced by the
# .prj a bake of the same name would write beside its mesh
cp "$T/d.asc" "$T/s.asc"
printf 'PROJCS["WGS 84 / UTM zone 32N",GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563]],PRIMEM["Greenwich",0],UNIT["degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],PARAMETER["latitude_of_origin",0],PARAMETER["central_meridian",9],PARAMETER["scale_factor",0.9996],PARAMETER["false_easting",500000],PARAMETER["false_northing",0],UNIT["metre",1]]' > "$T/s.prj"
cp "$T/s.prj" "$T/s.keep"
"$BIN" bake --height "$T/s.asc" -o "$T/s.obj" > /dev/null 2> "$T/err"
check '[ $? -eq 2 ] && cmp -s "$T/s.prj" "$T/s.keep" && [ ! -e "$T/s.obj" ] && grep -q "is the input" "$T/err"' \
      "a bake over its ESRI grid's own .prj: $(cat "$T/err")"
"$BIN" bake --height "$T/s.asc" -o "$T/s2.obj" > /dev/null 2> "$T/err"
check '[ $? -eq 0 ] && grep -q "UTM zone 32N" "$T/s2.prj"' "an ESRI grid with its .prj: $(cat "$T/err")"
"$BIN" bake --height "$T/d.tif" -o "$T/d.stl" > /dev/null 2> "$T/err"
check '[ $? -eq 2 ] && grep -q "STL holds float32" "$T/err" && [ ! -e "$T/d.stl" ]' "a CRS bake to STL: $(cat "$T/err")"

# A TIFF whose one block holds 39,578 interleaved bands (4.3 GB for a
# 13571 x 81 raster; found by fuzz_dem) is refused before GDAL allocates it
REG=$(dirname "$0")/../fuzz/regressions/dem/dem-interleaved-bands-bomb
[ -f "$REG" ] || bad "$REG missing"
tail -c +2 "$REG" > "$T/bands.tif"
"$BIN" bake --height "$T/bands.tif" -o "$T/bands.ply" > /dev/null 2> "$T/err"
check '[ $? -eq 1 ] && [ "$(wc -l < "$T/err")" -eq 1 ] && grep -q "far larger than its 13571x81 raster" "$T/err" && [ ! -e "$T/bands.ply" ]' \
      "a TIFF of 39,578 interleaved bands: $(cat "$T/err")"

# A tile of a georeferenced DEM reads only its window (and the margin its
# nodata fill needs): the same mesh, byte for byte, as the tile baked from
# the whole raster (--grid at the map's size reads it whole), with nodata
# holes on and across the tiles' borders, and --base (the whole map's
# lowest point); far less memory; the fallback where nodata runs wider
# than the fill's margin; and maps over 16384 a side as tiles.
awk 'BEGIN { W = 301; H = 257; srand(5)
    printf "ncols %d\nnrows %d\nxllcorner 500000\nyllcorner 5000000\ncellsize 30\nNODATA_value -9999\n", W, H
    split("150 128 9 100 40 3 75 200 14 290 10 6 200 128 5", c)
    for (j = 0; j < H; j++) { line = ""
        for (i = 0; i < W; i++) {
            nd = (i + j) % 97 == 0
            for (k = 1; k < 16; k += 3) if ((i - c[k]) ^ 2 + (j - c[k + 1]) ^ 2 <= c[k + 2] ^ 2) nd = 1
            v = 100 + 50 * sin(i * 0.07) * cos(j * 0.05) + 20 * sin(i * 0.31 + j * 0.17) + 2 * rand()
            line = line (i ? " " : "") (nd ? "-9999" : sprintf("%.2f", v)) }
        print line } }' > "$T/w.asc"
cp "$T/s.keep" "$T/w.prj"
for t in 0,0 1,0 2,0 0,1 1,1 2,1; do
    "$BIN" bake -q --height "$T/w.asc" --max-error 0.5m --base 5 --tiles 3,2 --tile $t -o "$T/win.ply" > /dev/null 2> "$T/err"
    "$BIN" bake -q --height "$T/w.asc" --grid 301x257 --max-error 0.5m --base 5 --tiles 3,2 --tile $t -o "$T/whole.ply" > /dev/null
    check 'cmp -s "$T/win.ply" "$T/whole.ply"' "tile $t from its window differs from the whole raster's: $(cat "$T/err")"
done
gdal_translate -q -of GTiff -ot Int16 -outsize 4097 4097 -r bilinear -a_srs EPSG:32632 -a_ullr 500000 5122910 622910 5000000 \
    "$DATA/height-earth-gebco-16bit.png" "$T/big.tif" || bad "gdal_translate of the GEBCO map"
win=$("$RSS" "$BIN" bake -q --height "$T/big.tif" --max-error 0.02 --tiles 4,4 --tile 1,2 -o "$T/bw.ply" | tail -1 | cut -d' ' -f1)
whole=$("$RSS" "$BIN" bake -q --height "$T/big.tif" --grid 4097x4097 --max-error 0.02 --tiles 4,4 --tile 1,2 -o "$T/bh.ply" | tail -1 | cut -d' ' -f1)
# the whole raster's heights are 32 MiB (its 16-bit samples), the window's
# 2: the window must save at least 24 of them (a difference, so it holds
# under ASan too)
check 'cmp -s "$T/bw.ply" "$T/bh.ply" && [ $((whole - win)) -gt 24576 ]' "a 4097^2 GeoTIFF's tile: $win KiB from its window, $whole KiB whole"
echo "tile 1,2 of 4x4 of a 4097^2 GeoTIFF: $win KiB peak from its window, $whole KiB from the whole raster"
# the same heights as Float32 are held as floats, 64 MiB: the Int16 raster's
# samples save at least 24 of them, and give the same mesh
gdal_translate -q -ot Float32 "$T/big.tif" "$T/bigf.tif" || bad "gdal_translate to Float32"
wholef=$("$RSS" "$BIN" bake -q --height "$T/bigf.tif" --grid 4097x4097 --max-error 0.02 --tiles 4,4 --tile 1,2 -o "$T/bf.ply" | tail -1 | cut -d' ' -f1)
check 'cmp -s "$T/bf.ply" "$T/bh.ply" && [ $((wholef - whole)) -gt 24576 ]' "a 4097^2 Int16 GeoTIFF read whole: $whole KiB, as Float32 $wholef KiB"
echo "the same tile read whole: $whole KiB peak from Int16 (its samples), $wholef KiB from Float32 (floats)"
awk 'BEGIN { W = 2600; print "ncols " W "\nnrows 20\nxllcorner 500000\nyllcorner 5000000\ncellsize 30\nNODATA_value -9999"
    for (j = 0; j < 20; j++) { line = ""; for (i = 0; i < W; i++) line = line (i ? " " : "") (i == 0 || i == W - 1 ? 10 + j + i / 100 : -9999); print line } }' > "$T/gap.asc"
cp "$T/s.keep" "$T/gap.prj"
for t in 0,0 1,0; do
    "$BIN" bake -q --height "$T/gap.asc" --max-error 0.1m --tiles 2,1 --tile $t -o "$T/gw.ply" > /dev/null 2> "$T/err"
    "$BIN" bake -q --height "$T/gap.asc" --grid 2600x20 --max-error 0.1m --tiles 2,1 --tile $t -o "$T/gh.ply" > /dev/null
    check 'cmp -s "$T/gw.ply" "$T/gh.ply"' "tile $t of a raster whose nodata runs 2598 pixels: $(cat "$T/err")"
done
gdal_translate -q -of GTiff -outsize 20000 40 -a_srs EPSG:32632 "$T/w.asc" "$T/long.tif" || bad "gdal_translate"
"$BIN" bake -q --height "$T/long.tif" --max-error 1m --tiles 2,1 --tile 1,0 -o "$T/long.ply" > /dev/null 2> "$T/err"
check '[ $? -eq 0 ] && [ -s "$T/long.ply" ]' "a tile of a 20000 x 40 DEM: $(cat "$T/err")"
"$BIN" bake -q --height "$T/long.tif" --max-error 1m -o "$T/long2.ply" > /dev/null 2> "$T/err"
check '[ $? -ne 0 ] && [ "$(wc -l < "$T/err")" -eq 1 ] && grep -q "as tiles with --max-error" "$T/err"' \
      "a 20000 x 40 DEM whole: $(cat "$T/err")"

finish test_bake
