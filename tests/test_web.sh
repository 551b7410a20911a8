#!/bin/sh
# test_web.sh DISPLACE COMPARE_PNG SITE - the effect browser (make web) in a
# real browser: Debian's chromium, headless, against the site served from
# 127.0.0.1. The page (?dump=1) leaves its frame as a PNG and its scene as
# a --scene file in the DOM, which --dump-dom prints once the page has run
# (virtual time). Checked: the frame of ?size=480x270&time=1.5&pause=1
# equals `displace render --size 480x270 --time 1.5` within SPEC 8; each
# parameter given in the query changes the frame as its flag does (and
# does change it); a saved scene renders the same frame through
# `displace render --scene`; #fps shows a number, #shader what runs; a bad
# value is skipped with a message naming its key; no console message.
set -u
BIN=$1
CMP=$2
SITE=$3
. "$(dirname "$0")/lib.sh"
for tool in chromium python3; do
    command -v $tool > /dev/null || { bad "$tool not found (scripts/deps.sh installs it)"; finish test_web; exit 1; }
done
[ -f "$SITE/index.html" ] && [ -f "$SITE/displace.wasm" ] || { bad "$SITE: no site (make web)"; finish test_web; exit 1; }

python3 -u -m http.server 0 --bind 127.0.0.1 -d "$SITE" > "$T/server" 2>&1 &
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
# time does not wait for the wasm to arrive: a page dumped before its first
# frame is loaded again (three tries).
page() {
    for try in 1 2 3; do
        load_page "$@"
        grep -q '<pre id="dump"' "$T/$2.dom" && break
    done
    sed -n 's/.*<pre id="dump" hidden="">data:image\/png;base64,\([^<]*\)<.*/\1/p' "$T/$2.dom" | base64 -d > "$T/$2.png" 2> /dev/null
    sed -n '/<pre id="dump-scene" hidden="">/,/<\/pre>/p' "$T/$2.dom" | sed 's/.*<pre id="dump-scene" hidden="">//; s/<\/pre>.*//' > "$T/$2.json"
}
load_page() {
    timeout 120 chromium --headless=new --no-sandbox --disable-gpu --use-angle=swiftshader --enable-unsafe-swiftshader \
        --user-data-dir="$T/profile" --enable-logging=stderr --log-level=0 --virtual-time-budget=20000 \
        --dump-dom "http://127.0.0.1:$port/index.html?$1&dump=1" > "$T/$2.dom" 2> "$T/$2.log"
}
# same A.png B.png: within SPEC 8
same() { "$CMP" "$T/$1.png" "$T/$2.png" > "$T/cmp" 2>&1; }

page "size=480x270&time=1.5&pause=1" base
"$BIN" render --size 480x270 --time 1.5 -o "$T/ref.png"
check 'same base ref' "the page's frame is not displace render's: $(cat "$T/cmp")"
echo "page vs displace render, 480x270 at 1.5 s: $(cat "$T/cmp")"
check 'grep -q "id=\"fps\">paused, [0-9.]* ms a frame" "$T/base.dom"' "#fps: $(grep -o 'id="fps">[^<]*' "$T/base.dom")"
check 'grep -q "id=\"shader\">CPU renderer, WebAssembly" "$T/base.dom"' "#shader: $(grep -o 'id="shader">[^<]*' "$T/base.dom")"
check '[ "$(grep -o "input type=\"range\"" "$T/base.dom" | wc -l)" -eq 17 ]' "17 sliders: $(grep -o 'input type="range"' "$T/base.dom" | wc -l)"
check '! grep -q "CONSOLE" "$T/base.log"' "console messages: $(grep CONSOLE "$T/base.log")"

# one value a parameter: the query's key and the flag's value
n=0
for c in "strength=0.08|--strength 0.08" "midlevel=0.4|--midlevel 0.4" "fresnel=0.2,2,3|--fresnel 0.2,2,3" \
         "material=0.4,1,0.2|--material 0.4,1,0.2" "cutoff=0.5|--cutoff 0.5" "env-yaw=90|--env-yaw 90" \
         "rotate=10,20,5|--rotate 10,20,5" "fov=40|--fov 40" "pulse=100|--pulse 100" "background=env|--background env" \
         "time=2.5|--time 2.5"; do
    q=${c%%|*} flag=${c#*|} at="time=1.5" atflag="--time 1.5"
    [ "${q%%=*}" = time ] && at="" atflag=""
    n=$((n + 1))
    page "size=240x136&pause=1&$at&$q" p$n
    "$BIN" render --size 240x136 $atflag $flag -o "$T/r$n.png"
    [ $n -eq 1 ] && "$BIN" render --size 240x136 --time 1.5 -o "$T/plain.png"
    check 'same p$n r$n' "?$q is not $flag: $(cat "$T/cmp")"
    check '! same p$n plain' "?$q does not change the frame"
done

# a saved scene renders the same frame; a bad value is skipped by name
page "size=240x136&time=1.5&pause=1&strength=0.07&fresnel=0.1,1.5,2" saved
"$BIN" render --scene "$T/saved.json" -o "$T/fromscene.png" 2> "$T/err"
check 'same saved fromscene' "displace render --scene of the page's scene: $(cat "$T/cmp") $(cat "$T/err") $(cat "$T/saved.json")"
page "size=240x136&time=1.5&pause=1&strength=abc&fov=7e9x" badq
check 'grep -q "ignored: strength (not a valid value), fov (not a valid value)" "$T/badq.dom" && same badq plain' \
      "bad query values: $(grep -o 'id="message">[^<]*' "$T/badq.dom")"

finish test_web
