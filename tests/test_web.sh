#!/bin/sh
# test_web.sh DISPLACE COMPARE_PNG SITE MAKE_PNG DATA - the effect browser (make web) in a
# real browser: Debian's chromium, headless, against the site served from
# 127.0.0.1. The page (?dump=1) leaves its frame as a PNG and its scene as
# a --scene file in the DOM, which --dump-dom prints once the page has run
# (virtual time). Checked, on the CPU path (wasm) and the WebGL2 one
# (SwiftShader): the frame of ?size=480x270&time=1.5&pause=1 equals
# `displace render --size 480x270 --time 1.5` (SPEC 8; see near() for
# WebGL2); each parameter given in the query changes the frame as its flag
# does (and does change it); a saved scene renders the same frame through
# `displace render --scene`; #fps shows a number, #shader what runs (the
# GLSL on WebGL2); a bad value is skipped with a message naming its key;
# no console message.
set -u
BIN=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
CMP=$2
SITE=$3
MAKE_PNG=$4
DATA=$5
. "$(dirname "$0")/lib.sh"
for tool in chromium python3 node pnmtopng; do
    command -v $tool > /dev/null || { bad "$tool not found (scripts/deps.sh installs it)"; finish test_web; exit 1; }
done
[ -f "$SITE/index.html" ] && [ -f "$SITE/displace.wasm" ] || { bad "$SITE: no site (make web)"; finish test_web; exit 1; }

# the site, and beside it the files the query names (?height=h.png): a
# height map, an HDR environment, and bad ones: text, a cut HDR, a PNG
# bomb (20000 x 20000), an HDR bomb's header, a JPEG cut short
mkdir "$T/site"
cp -r "$SITE"/. "$T/site/"
gdal_translate -q -of PNG -srcwin 300 300 256 256 "$DATA/height-rock05-polyhaven-8bit.png" "$T/site/h.png" || bad "gdal_translate"
cp "$DATA/env-dresden-square-1k.hdr" "$T/site/e.hdr"
echo "not an image" > "$T/site/bad.png"
head -c 3000 "$DATA/env-dresden-square-1k.hdr" > "$T/site/cut.hdr"
"$MAKE_PNG" 20000 20000 "$T/site/bomb.png" || bad "make_png"
printf '#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 100000\n' > "$T/site/bomb.hdr"
head -c 600 "$DATA/disp-bricks102-ambientcg.jpg" > "$T/site/cut.jpg"
# and good ones the browser's decoder alone would read wrong: 16-bit PNGs
# (browsers decode them to 8 bits), Adam7-interlaced too, a logo whose alpha
# a 2D canvas would premultiply; written by netpbm, an encoder not ours
pngtopam "$DATA/height-earth-gebco-16bit.png" | pamcut -left 300 -top 300 -width 256 -height 256 > "$T/g.pam" &&
    pnmtopng "$T/g.pam" > "$T/site/g16.png" && pnmtopng -interlace "$T/g.pam" > "$T/site/g16i.png" &&
    pngtopam "$DATA/decal-ferris.png" | pamdepth 65535 > "$T/f.ppm" && pngtopam -alpha "$DATA/decal-ferris.png" | pamdepth 65535 > "$T/f.pgm" &&
    pnmtopng -force -interlace -alpha="$T/f.pgm" "$T/f.ppm" > "$T/site/ferris16i.png" ||
    bad "netpbm (scripts/deps.sh installs it)"
cp "$DATA/decal-ferris.png" "$T/site/ferris.png"
head -c 5000 "$T/site/g16.png" > "$T/site/cut16.png"
python3 -c 'import sys; b = bytearray(open(sys.argv[1], "rb").read()); b[200] ^= 1; open(sys.argv[2], "wb").write(b)' \
    "$T/site/g16.png" "$T/site/crc16.png" || bad "python3"
# png16.js against libpng (netpbm's pngtopam) on every 16-bit layout: grey,
# grey + alpha, RGB, RGBA, tRNS keys, Adam7 with empty passes (1x1, 3x2),
# an odd size; and an 8-bit file, which it leaves to the browser
python3 - "$T" <<'PY' || bad "python3"
import random, struct, sys
random.seed(1)
w, h, t = 37, 23, sys.argv[1]
v = [(x * 1771 + y * 913 + random.randint(0, 300)) % 65536 if (x + y) % 7 else 1000 for y in range(h) for x in range(w)]
def pnm(name, magic, rows, per):
    open(f"{t}/{name}", "wb").write(b"%s %d %d 65535\n" % (magic, rows[0], rows[1]) + b"".join(struct.pack(">" + "H" * len(per(p)), *per(p)) for p in rows[2]))
pnm("s.pgm", b"P5", (w, h, v), lambda p: (p,))
pnm("a.pgm", b"P5", (w, h, v), lambda p: (p * 7 % 65536,))
pnm("c.ppm", b"P6", (w, h, v), lambda p: (p, p * 3 % 65536, p * 5 % 65536))
pnm("one.pgm", b"P5", (1, 1, [4660]), lambda p: (p,))
pnm("three.pgm", b"P5", (3, 2, list(range(0, 60000, 10000))), lambda p: (p,))
PY
key="-transparent==rgb:03e8/03e8/03e8"
pnmtopng -force $key "$T/s.pgm" > "$T/p1.png" && pnmtopng -force -interlace $key "$T/c.ppm" > "$T/p2.png" &&
    pnmtopng -force -interlace -alpha="$T/a.pgm" "$T/s.pgm" > "$T/p3.png" && pnmtopng -force -alpha="$T/a.pgm" "$T/c.ppm" > "$T/p4.png" &&
    pnmtopng -force "$T/c.ppm" > "$T/p5.png" && pnmtopng -force -interlace "$T/one.pgm" > "$T/p6.png" &&
    pnmtopng -force -interlace "$T/three.pgm" > "$T/p7.png" && cp "$T/site/g16i.png" "$T/p8.png" &&
    cp "$T/site/ferris16i.png" "$T/p9.png" && cp "$DATA/decal-ferris.png" "$T/p10.png" || bad "netpbm"
set --
for k in 1 2 3 4 5 6 7 8 9 10; do pngtopam -alphapam "$T/p$k.png" > "$T/p$k.pam"; set -- "$@" "$T/p$k.png" "$T/p$k.pam"; done
node "$(dirname "$0")/png16_check.js" "$SITE/png16.js" "$@" > "$T/png16" 2>&1; rc=$?
check '[ $rc -eq 0 ]' "web/png16.js is not libpng: $(grep -v 'as libpng' "$T/png16")"
cp "$DATA/disp-bricks102-ambientcg.jpg" "$T/site/bricks.jpg"
cp "$DATA/env-daysky046a-ambientcg-1k.jpg" "$T/site/sky.jpg"
python3 -u -m http.server 0 --bind 127.0.0.1 -d "$T/site" > "$T/server" 2>&1 &
server=$!
trap 'kill $server 2> /dev/null; rm -rf "$T"' EXIT
port=
for i in 1 2 3 4 5 6 7 8 9 10; do
    port=$(sed -n 's/.* port \([0-9]*\).*/\1/p' "$T/server" | head -1)
    [ -n "$port" ] && break
    sleep 0.5
done
[ -n "$port" ] || { bad "the server did not start: $(cat "$T/server")"; finish test_web; exit 1; }

# page QUERY NAME: loads index.html?QUERY&dump=1; NAME.png (the frame),
# NAME.json (its scene), NAME.dom, NAME.log (the browser's log). Virtual
# time does not wait for the wasm, nor for the browser's image decoder: a
# page dumped before its first frame is loaded again (five tries), and then
# through web_drive.js, which waits for the frame in real time (a 1024x512
# JPEG environment missed all five tries once, the machine slow under the
# rest of CI).
page() {
    for try in 1 2 3 4 5; do
        load_page "$@"
        grep -q '<pre id="dump"' "$T/$2.dom" && break
    done
    if ! grep -q '<pre id="dump"' "$T/$2.dom"; then
        mkdir -p "$T/drive-$2"
        node "$(dirname "$0")/web_drive.js" "http://127.0.0.1:$port/index.html?$1&dump=1" "$T/drive-$2" \
            > "$T/drive-$2/log" 2>&1 && cp "$T/drive-$2/0.dom" "$T/$2.dom"
    fi
    sed -n 's/.*<pre id="dump" hidden="">data:image\/png;base64,\([^<]*\)<.*/\1/p' "$T/$2.dom" | base64 -d > "$T/$2.png" 2> /dev/null
    sed -n '/<pre id="dump-scene" hidden="">/,/<\/pre>/p' "$T/$2.dom" | sed 's/.*<pre id="dump-scene" hidden="">//; s/<\/pre>.*//' > "$T/$2.json"
}
load_page() {
    timeout 120 chromium --headless=new --no-sandbox --disable-gpu --use-angle=swiftshader --enable-unsafe-swiftshader \
        --user-data-dir="$T/profile" --enable-logging=stderr --log-level=0 --virtual-time-budget=20000 \
        --dump-dom "http://127.0.0.1:$port/index.html?$1&dump=1" > "$T/$2.dom" 2> "$T/$2.log"
}
# same A.png B.png: within SPEC 8 (40 dB, 99.5% of pixels within 2/255)
same() { "$CMP" "$T/$1.png" "$T/$2.png" > "$T/cmp" 2>&1; }
# near A.png B.png: SwiftShader's WebGL2 against the CPU: 40 dB and 98.5%
# of pixels within 2/255 (SPEC 8 asks 99.5). SwiftShader snaps vertices to
# 1/16 pixel (GL_SUBPIXEL_BITS 4) and interpolates from the snapped
# positions, which on the relief's steep walls moves the reflection vector
# enough to cross the environment's sharp edges: the CPU renderer built to
# interpolate from 1/16-pixel positions gives SwiftShader's frame to 91.5 dB,
# every pixel within 2/255 (llvmpipe snaps to 1/256, as GPUs do, and its GL
# meets SPEC 8 on every scene: test_gl). A wrong parameter costs far more
# (10-35 dB).
near() {
    "$CMP" "$T/$1.png" "$T/$2.png" > "$T/cmp" 2>&1
    awk '/PSNR/ { psnr = $2 + 0; within = $4 + 0 } END { exit !(psnr >= 40 && within >= 98.5) }' "$T/cmp"
}

"$BIN" render --size 480x270 --time 1.5 -o "$T/ref.png"
page "size=480x270&time=1.5&pause=1&backend=cpu" base
same base ref; rc=$?
check '[ $rc -eq 0 ]' "the page's CPU frame is not displace render's: $(cat "$T/cmp")"
echo "page (CPU, wasm) vs displace render, 480x270 at 1.5 s: $(cat "$T/cmp")"
check 'grep -q "id=\"fps\">paused, [0-9.]* ms a frame (480x270, CPU, wasm)" "$T/base.dom"' "#fps: $(grep -o 'id="fps">[^<]*' "$T/base.dom")"
check 'grep -q "id=\"shader\">CPU renderer, WebAssembly" "$T/base.dom"' "#shader: $(grep -o 'id="shader">[^<]*' "$T/base.dom")"
check '[ "$(grep -o "input type=\"range\"" "$T/base.dom" | wc -l)" -eq 17 ]' "17 sliders: $(grep -o 'input type="range"' "$T/base.dom" | wc -l)"
check '! grep -q "CONSOLE" "$T/base.log"' "console messages: $(grep CONSOLE "$T/base.log")"
page "size=480x270&time=1.5&pause=1" glbase
near glbase ref; rc=$?
check '[ $rc -eq 0 ]' "the page's WebGL2 frame is not displace render's: $(cat "$T/cmp")"
echo "page (WebGL2, SwiftShader) vs displace render, 480x270 at 1.5 s: $(cat "$T/cmp")"
check 'grep -q "id=\"fps\">paused, [0-9.]* ms a frame (480x270, WebGL2)" "$T/glbase.dom"' "#fps (GL): $(grep -o 'id="fps">[^<]*' "$T/glbase.dom")"
check 'grep -q "void main() {" "$T/glbase.dom" && grep -q "texelFetch" "$T/glbase.dom"' "#shader holds no GLSL on the WebGL2 path"
# the GL driver's messages (ReadPixels stalls) are the browser's, not the page's
check '! grep "CONSOLE" "$T/glbase.log" | grep -qv "GL Driver Message"' "console messages (GL): $(grep CONSOLE "$T/glbase.log")"

# one value a parameter: the query's key and the flag's value, on both paths
n=0
for c in "strength=0.08|--strength 0.08" "midlevel=0.4|--midlevel 0.4" "fresnel=0.2,2,3|--fresnel 0.2,2,3" \
         "material=0.4,1,0.2|--material 0.4,1,0.2" "cutoff=0.5|--cutoff 0.5" "env-yaw=90|--env-yaw 90" \
         "rotate=10,20,5|--rotate 10,20,5" "fov=40|--fov 40" "pulse=100|--pulse 100" "background=env|--background env" \
         "time=2.5|--time 2.5"; do
    q=${c%%|*} flag=${c#*|} at="time=1.5" atflag="--time 1.5"
    [ "${q%%=*}" = time ] && at="" atflag=""
    n=$((n + 1))
    [ $n -eq 1 ] && "$BIN" render --size 240x136 --time 1.5 -o "$T/plain.png"
    "$BIN" render --size 240x136 $atflag $flag -o "$T/r$n.png"
    page "size=240x136&pause=1&$at&$q&backend=cpu" p$n
    same p$n r$n; rc=$?
    check '[ $rc -eq 0 ]' "?$q is not $flag (CPU): $(cat "$T/cmp")"
    check '! same p$n plain' "?$q does not change the frame (CPU)"
    "$BIN" render --size 480x270 $atflag $flag -o "$T/R$n.png"
    page "size=480x270&pause=1&$at&$q&backend=gl" g$n
    near g$n R$n; rc=$?
    echo "WebGL2 ?$q against $flag: $(cat "$T/cmp")"
    check '[ $rc -eq 0 ]' "?$q is not $flag (WebGL2): $(cat "$T/cmp")"
done

# images the query names: used as the flags use them; a bad one leaves a
# line and the built-in in place
"$BIN" render --size 240x136 --time 1.5 --height "$T/site/h.png" -o "$T/rh.png"
page "size=240x136&time=1.5&pause=1&backend=cpu&height=h.png" qh
same qh rh; rc=$?
check '[ $rc -eq 0 ] && grep -q "h.png: 256x256" "$T/qh.dom"' "?height=h.png is not --height h.png: $(cat "$T/cmp")"
"$BIN" render --size 240x136 --time 1.5 --env "$T/site/e.hdr" -o "$T/re.png"
page "size=240x136&time=1.5&pause=1&backend=cpu&env=e.hdr" qe
same qe re; rc=$?
check '[ $rc -eq 0 ] && grep -q "e.hdr: read" "$T/qe.dom"' "?env=e.hdr is not --env e.hdr: $(cat "$T/cmp")"
# decoded as the library decodes them: the same frame as the flag's
for c in "height=g16.png|--height g16.png" "height=g16i.png|--height g16i.png" "logo=ferris.png|--logo ferris.png" \
         "logo=ferris16i.png|--logo ferris16i.png" "height=bricks.jpg|--height bricks.jpg" "env=sky.jpg|--env sky.jpg"; do
    q=${c%%|*} flag=${c#*|}
    (cd "$T/site" && "$BIN" render --size 240x136 --time 1.5 $flag -o "$T/rf.png")
    page "size=240x136&time=1.5&pause=1&backend=cpu&$q" qf
    same qf rf; rc=$?
    check '[ $rc -eq 0 ] && grep -q "${q#*=}: [0-9]*x[0-9]*" "$T/qf.dom"' "?$q is not $flag: $(cat "$T/cmp") $(grep -o 'id="message">[^<]*' "$T/qf.dom")"
    echo "?$q against $flag: $(cat "$T/cmp")"
    case $q in *16*) check 'grep -q "${q#*=}: [0-9]*x[0-9]*, 16 bits" "$T/qf.dom"' "?$q not read at 16 bits";; esac
done
for c in "height=bad.png|bad.png: not used" "env=cut.hdr|cut.hdr: not used (cut.hdr: corrupt HDR" \
         "height=bomb.png|bomb.png: not used (20000x20000 is over the image limit" \
         "env=bomb.hdr|bomb.hdr: not used (bomb.hdr: image is 100000x100000, above the limit" \
         "height=cut.jpg|cut.jpg: not used" "height=cut16.png|cut16.png: not used (file is truncated)" \
         "height=crc16.png|crc16.png: not used (IDAT: CRC error)" \
         "env=http://192.0.2.1/x.hdr|only the site's own files are read"; do
    q=${c%%|*} why=${c#*|}
    page "size=240x136&time=1.5&pause=1&backend=cpu&$q" qb
    same qb plain; rc=$?
    check '[ $rc -eq 0 ] && grep -qF "$why" "$T/qb.dom"' "?$q: $(grep -o 'id="message">[^<]*' "$T/qb.dom") $(cat "$T/cmp")"
done

# a saved scene renders the same frame; a bad value is skipped by name
page "size=240x136&time=1.5&pause=1&strength=0.07&fresnel=0.1,1.5,2&backend=cpu" saved
"$BIN" render --scene "$T/saved.json" -o "$T/fromscene.png" 2> "$T/err"
same saved fromscene; rc=$?
check '[ $rc -eq 0 ]' "displace render --scene of the page's scene: $(cat "$T/cmp") $(cat "$T/err") $(cat "$T/saved.json")"
# as a person does it (tests/web_drive.js: DevTools on a pipe): a scene
# file loaded with "Load scene", then a height map dropped on the view, a
# logo and an environment chosen in their pickers; after each, the frame of
# the same flags
mkdir "$T/drive"
node "$(dirname "$0")/web_drive.js" "http://127.0.0.1:$port/index.html?size=240x136&time=1.5&pause=1&backend=cpu&dump=1" \
    "$T/drive" "pick:load:$T/saved.json" "drop:$T/site/h.png" "pick:file-logo:$T/site/ferris.png" \
    "pick:file-env:$T/site/sky.jpg" > "$T/drive.log" 2>&1; rc=$?
check '[ $rc -eq 0 ]' "web_drive: $(cat "$T/drive.log")"
k=0 flags="--scene $T/saved.json"
for add in "" "--height $T/site/h.png" "--logo $T/site/ferris.png" "--env $T/site/sky.jpg"; do
    k=$((k + 1)) flags="$flags $add"
    "$BIN" render $flags -o "$T/drive/r$k.png"
    cp "$T/drive/$k.png" "$T/d$k.png" 2> /dev/null
    cp "$T/drive/r$k.png" "$T/dr$k.png"
    same d$k dr$k; rc=$?
    check '[ $rc -eq 0 ]' "step $k of the drive (\"$(cat "$T/drive/$k.txt" 2> /dev/null)\") is not displace render $flags: $(cat "$T/cmp")"
    echo "drive step $k ($(cat "$T/drive/$k.txt" 2> /dev/null)) against displace render $flags: $(cat "$T/cmp")"
done
page "size=240x136&time=1.5&pause=1&strength=abc&fov=7e9x&backend=cpu" badq
check 'grep -q "ignored: strength (not a valid value), fov (not a valid value)" "$T/badq.dom" && same badq plain' \
      "bad query values: $(grep -o 'id="message">[^<]*' "$T/badq.dom")"

finish test_web
