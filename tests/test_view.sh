#!/bin/sh
# test_view.sh DISPLACE COMPARE_PNG - `displace view` under Xvfb: the
# window's pixels after N frames at a fixed time are `displace render`'s of
# the same time and options, bit for bit, for both backends, with 1 and 4
# samples; keys sent through xdotool change the state (the viewer prints
# each change); no display gives one clear error. Skips (77) without
# xvfb-run/xdotool unless DSP_REQUIRE_GL.
set -u
BIN=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
CMP=$(cd "$(dirname "$2")" && pwd)/$(basename "$2")
if ! command -v xvfb-run > /dev/null || ! command -v xdotool > /dev/null; then
    echo "SKIP: xvfb-run or xdotool not installed"
    [ -n "${DSP_REQUIRE_GL:-}" ] && exit 1
    exit 77
fi
# One X server for the whole test: back-to-back `xvfb-run -a` calls can race
# for the number of a server that is still shutting down (the key test then
# found no display, in two CI runs here).
if [ -z "${DSP_UNDER_XVFB:-}" ]; then
    DSP_UNDER_XVFB=1 exec timeout 480 xvfb-run -a -s "-screen 0 640x480x24" sh "$0" "$@"
fi
. "$(dirname "$0")/lib.sh"

: > "$T/cmp"
for samples in 1 4; do
    OPTS="--size 240x160 --time 1.3 --strength 0.1 --background env --samples $samples"
    for backend in cpu gl; do
        name=$backend-$samples
        timeout 120 "$BIN" view $OPTS --backend $backend --pause \
            --screenshot-after 3 -o "$T/view-$name.png" > "$T/out" 2> "$T/err"
        check '[ $? -eq 0 ] && [ -f "$T/view-$name.png" ]' "view --backend $backend --samples $samples: $(cat "$T/err")"
        "$BIN" render $OPTS --backend $backend -o "$T/render-$name.png"
        "$CMP" "$T/view-$name.png" "$T/render-$name.png" > "$T/cmp"
        check 'cmp -s "$T/view-$name.png" "$T/render-$name.png"' \
              "view and render differ ($backend, $samples samples): $(cat "$T/cmp")"
        echo "view vs render, $backend, $samples samples: $(cat "$T/cmp")"
    done
done

# The key runs below share these: start_view NAME ARGS... starts the viewer
# (stdout and stderr to $T/NAME.out, .err) and waits for its window;
# stop_view waits for it to quit (after q), then kills it; its status is the
# viewer's.
cat > "$T/viewer.sh" <<'VIEWER'
start_view() {
    name=$1; shift
    "$BIN" view "$@" > "$T/$name.out" 2> "$T/$name.err" &
    pid=$!
    n=0
    while ! xdotool search --name displace > /dev/null 2>&1 && [ $n -lt 100 ]; do sleep 0.1; n=$((n + 1)); done
    win=$(xdotool search --name displace | head -1)
}
stop_view() {
    n=0
    while kill -0 $pid 2> /dev/null && [ $n -lt 100 ]; do sleep 0.1; n=$((n + 1)); done
    kill $pid 2> /dev/null
    wait $pid
}
VIEWER

# run_view NAME SCRIPT ARGS: a key run, again (up to three times) when the
# viewer found no display: under load SDL has failed to reach the Xvfb that
# served the run before it a moment earlier (CI, and an ASan run here).
run_view() {
    name=$1; shift
    for try in 1 2 3; do
        (cd "$T" && timeout 120 sh "$@")
        grep -q "cannot open the display" "$T/$name.err" 2> /dev/null || break
        echo "test_view: the $name run found no display ($(tr '\n' ' ' < "$T/$name.err")), try $try"
    done
}

# Keys through xdotool: each changes the state, which the viewer prints.
cat > "$T/keys.sh" <<KEYS
T="$T" BIN="$BIN"
. "$T/viewer.sh"
start_view keys --size 160x120 --pause
for k in Up Up Down bracketright bracketleft bracketleft b e space space s; do
    xdotool key --window "\$win" \$k
    sleep 0.15
done
xdotool key --window "\$win" q
stop_view
echo "exit \$?" >> "$T/keys.out"
KEYS
# Ctrl+S saves the state as a scene file and prints the render command:
# both give the window's frame bit for bit (paused; strength, environment
# yaw and background changed by keys first, S saving the window).
cat > "$T/save.sh" <<SAVE
T="$T" BIN="$BIN"
. "$T/viewer.sh"
start_view save --size 160x120 --pause --time 0.7 --pulse 100 -o "$T/shot.png"
for k in h Up e b ctrl+s s q; do
    xdotool key --window "\$win" \$k
    sleep 0.3
done
stop_view
SAVE
run_view save "$T/save.sh"
check '[ -f "$T/displace-view-0.json" ] && grep -q "^scene displace-view-0.json" "$T/save.out"' \
      "Ctrl+S saved no scene: $(cat "$T/save.out" "$T/save.err")"
(cd "$T" && "$BIN" render --scene displace-view-0.json -o "$T/from-scene.png")
check 'cmp -s "$T/shot.png" "$T/from-scene.png"' "render --scene differs from the window: $("$CMP" "$T/shot.png" "$T/from-scene.png")"
line=$(grep "^displace render" "$T/save.out" | sed "s|^displace|\"$BIN\"|")
(cd "$T" && eval "$line")
check 'cmp -s "$T/shot.png" "$T/frame.png"' "the printed command line differs from the window: $line"

# The on-screen display: on at start (the window differs from render), off
# with H (equal to render, bit for bit); Tab and Right change the selected
# parameter and the panel shows it; a click selects a row, the wheel
# changes it, so does a drag along it; off the panel a drag orbits and the
# wheel zooms; G and F2 turn pages. Each shot is S of the window, paused.
cat > "$T/osd.sh" <<OSD
T="$T" BIN="$BIN"
. "$T/viewer.sh"
start_view osd --size 480x400 --pause --time 0.9
shot() { xdotool key --window "\$win" s; sleep 0.4; mv displace-view-\$1.png osd-\$2.png; }
sleep 0.5
shot 0 on
xdotool key --window "\$win" h; sleep 0.3; shot 1 off
xdotool key --window "\$win" h; sleep 0.3
for k in Tab Tab shift+Right shift+Left Right Right; do xdotool key --window "\$win" \$k; sleep 0.2; done
shot 2 changed
xdotool key --window "\$win" h; sleep 0.3; shot 3 changed-off
xdotool key --window "\$win" h; sleep 0.3
# line 15 of the panel (row 14, time): 16-pixel lines of DejaVu Sans Mono at 13 points from y = 8
xdotool mousemove --window "\$win" 40 \$((8 + 16 * 15 + 6)); sleep 0.2
xdotool click --window "\$win" 1; sleep 0.2; xdotool click --window "\$win" 4; sleep 0.3
xdotool click --window "\$win" 5; sleep 0.3; xdotool click --window "\$win" 4; sleep 0.3
# a drag along line 14 (row 13, fov): 40 pixels right are 10 steps
xdotool mousemove --window "\$win" 40 \$((8 + 16 * 14 + 6)); sleep 0.2
xdotool mousedown 1; sleep 0.1
for dx in 10 10 10 10; do xdotool mousemove_relative -- \$dx 0; sleep 0.05; done
xdotool mouseup 1; sleep 0.3
# and back: 20 pixels left are 5 steps down, then 20 right 5 up again
xdotool mousedown 1; sleep 0.1
for dx in -10 -10; do xdotool mousemove_relative -- \$dx 0; sleep 0.05; done
xdotool mouseup 1; sleep 0.3
xdotool mousedown 1; sleep 0.1
for dx in 10 10; do xdotool mousemove_relative -- \$dx 0; sleep 0.05; done
xdotool mouseup 1; sleep 0.3
# the sliders: line 2 (row 0, strength, 0.000-0.100) has its 16 cells from
# column 17 of 8-pixel cells (DejaVu Sans Mono, 13 points) after x = 10: a
# click on the last cell's centre sets 0.1, on cell 7 7/15 of the range; a
# drag from there to left of the slider sets 0
xdotool mousemove --window "\$win" \$((10 + 8 * 32 + 4)) \$((8 + 16 * 1 + 6)); sleep 0.2
xdotool click --window "\$win" 1; sleep 0.3
xdotool mousemove --window "\$win" \$((10 + 8 * 24 + 4)) \$((8 + 16 * 1 + 6)); sleep 0.2
xdotool mousedown 1; sleep 0.1
for dx in -40 -40 -40; do xdotool mousemove_relative -- \$dx 0; sleep 0.05; done
xdotool mouseup 1; sleep 0.3
xdotool key --window "\$win" h; sleep 0.3; shot 4 strength-0
xdotool key --window "\$win" h; sleep 0.3
# off the panel (display off, as the shots): a drag orbits, the wheel zooms
xdotool key --window "\$win" h; sleep 0.3; shot 5 pre-orbit
xdotool mousemove --window "\$win" 420 350; sleep 0.2
xdotool mousedown 1; sleep 0.1
for dx in 10 10 10; do xdotool mousemove_relative -- \$dx 0; sleep 0.05; done
xdotool mouseup 1; sleep 0.3; shot 6 orbited
xdotool click --window "\$win" 5; sleep 0.3; shot 7 zoomed
xdotool key --window "\$win" h; sleep 0.3
for k in g g g g F2 F2; do xdotool key --window "\$win" \$k; sleep 0.3; done
xdotool key --window "\$win" q
stop_view
OSD
run_view osd "$T/osd.sh"
out=$(cat "$T/osd.out")
"$BIN" render --size 480x400 --time 0.9 -o "$T/osd-render.png"
"$BIN" render --size 480x400 --time 0.9 --fresnel 0.04,1,2 -o "$T/osd-render2.png"
check '[ -f "$T/osd-on.png" ] && ! cmp -s "$T/osd-on.png" "$T/osd-render.png"' "the display is not on at start: $out $(cat "$T/osd.err")"
check 'cmp -s "$T/osd-off.png" "$T/osd-render.png"' "with H the window is not the render: $("$CMP" "$T/osd-off.png" "$T/osd-render.png")"
check 'echo "$out" | grep -q "^select fresnel bias" && echo "$out" | grep -q "^fresnel bias 0.04"' "Tab, Right: $out"
# each step both ways: Shift+Right then Shift+Left (10 steps), the wheel
# down then up, a drag left then right (the order of the lines printed)
bias=$(echo "$out" | grep "^fresnel bias" | tr '\n' '|')
check '[ "$bias" = "fresnel bias 0.2|fresnel bias 0|fresnel bias 0.02|fresnel bias 0.04|" ]' "Shift+Right, Shift+Left, Right, Right: $bias"
times=$(echo "$out" | grep "^time " | tr '\n' '|')
check '[ "$times" = "time 0.95|time 0.9|time 0.95|" ]' "the wheel up, down, up on the time row: $times"
fovs=$(echo "$out" | grep "^fov " | tr '\n' '|')   # 10 pixels a move, 4 pixels a step
check '[ "$fovs" = "fov 62.5|fov 65|fov 67.5|fov 70|fov 67.5|fov 65|fov 67.5|fov 70|" ]' \
      "a drag right 40, left 20, right 20 on the fov row: $fovs"
check 'cmp -s "$T/osd-changed-off.png" "$T/osd-render2.png"' "the changed fresnel bias is not the render's: $("$CMP" "$T/osd-changed-off.png" "$T/osd-render2.png")"
check '"$CMP" "$T/osd-on.png" "$T/osd-changed.png" | grep -qv "PSNR inf"' "the panel does not show the change"
check 'echo "$out" | grep -q "^select time" && echo "$out" | grep -q "^time 0.95"' "click and wheel on the panel: $out"
check 'echo "$out" | grep -q "^select fov" && echo "$out" | grep "^fov " | tail -1 | grep -qx "fov 70"' \
      "a drag on the panel: $out"
strengths=$(echo "$out" | grep "^strength " | tr '\n' '|')
check 'echo "$strengths" | grep -q "^strength 0.1|strength 0.0467|" && echo "$strengths" | grep -q "|strength 0|$"' \
      "a click on the strength slider's last cell, then a drag from cell 7 off its left end: $strengths"
"$BIN" render --size 480x400 --time 0.95 --fresnel 0.04,1,2 --fov 70 --strength 0 -o "$T/osd-render3.png"
check 'cmp -s "$T/osd-strength-0.png" "$T/osd-render3.png"' "strength 0 set by the slider is not the render's: $("$CMP" "$T/osd-strength-0.png" "$T/osd-render3.png")"
# (each a change well past SPEC 8's tolerance, not a rounding of the eye)
check '[ -f "$T/osd-orbited.png" ] && ! "$CMP" "$T/osd-pre-orbit.png" "$T/osd-orbited.png" > /dev/null' \
      "a drag off the panel did not orbit"
check '[ -f "$T/osd-zoomed.png" ] && ! "$CMP" "$T/osd-orbited.png" "$T/osd-zoomed.png" > /dev/null' \
      "the wheel off the panel did not zoom"
pages=$(echo "$out" | grep "^page " | tr '\n' '|')
check '[ "$pages" = "page glsl vertex|page glsl pixel|page shaders|page parameters|page keys|page parameters|" ]' \
      "G four times, F2 twice: $pages"

# Every row of the panel, on both backends: Right (Left for material b,
# where 0.53 + 0.02 is not the float 0.55) then Tab, from the first row to
# the last; the viewer prints each new value, and the window then equals a
# render given every one of them as flags, bit for bit (the values are
# chosen so that the viewer's float sums are the floats the flags parse to).
cat > "$T/rows.sh" <<ROWS
T="$T" BIN="$BIN"
. "$T/viewer.sh"
start_view rows-\$1 --size 320x240 --pause --time 0.9 --backend \$1
sleep 0.5
for row in \$(seq 0 16); do
    [ \$row -eq 7 ] && key=Left || key=Right
    xdotool key --window "\$win" \$key; sleep 0.15
    xdotool key --window "\$win" Tab; sleep 0.15
done
xdotool key --window "\$win" h; sleep 0.3
xdotool key --window "\$win" s; sleep 0.5
mv displace-view-0.png rows-\$1.png
xdotool key --window "\$win" q
stop_view
ROWS
ROW_VALUES="strength 0.055|midlevel 0.02|fresnel bias 0.02|fresnel scale 1.05|fresnel power 2.25|material r 1.02|material g 1|material b 0.51|cutoff 0.02|env yaw 5|pitch 5|yaw 5|roll 5|fov 61|time 0.95|pulse bpm 5|background env"
for backend in cpu gl; do
    run_view rows-$backend "$T/rows.sh" $backend
    out=$(cat "$T/rows-$backend.out")
    missing=$(echo "$ROW_VALUES" | tr '|' '\n' | while read -r want; do
        echo "$out" | grep -qx "$want" || printf '"%s" ' "$want"; done)
    check '[ -z "$missing" ]' "$backend: the viewer did not print $missing: $out $(cat "$T/rows-$backend.err")"
    "$BIN" render --size 320x240 --backend $backend --strength 0.055 --midlevel 0.02 --fresnel 0.02,1.05,2.25 \
        --material 1.02,1,0.51 --cutoff 0.02 --env-yaw 5 --rotate 5,5,5 --fov 61 --time 0.95 --pulse 5 \
        --background env -o "$T/rows-render-$backend.png"
    check 'cmp -s "$T/rows-$backend.png" "$T/rows-render-$backend.png"' \
          "$backend: every row changed, the window is not the render: $("$CMP" "$T/rows-$backend.png" "$T/rows-render-$backend.png")"
done

run_view keys "$T/keys.sh"
out=$(cat "$T/keys.out")
check 'echo "$out" | grep -q "^strength x1.250"' "Up did not raise the strength: $out"
check 'echo "$out" | grep -q "^strength x1.56" && echo "$out" | grep -q "^strength x1.250$"' "Up/Down: $out"
check 'echo "$out" | grep -q "^fresnel power 2.25" && echo "$out" | grep -q "^fresnel power 1.75"' "[ ]: $out"
check 'echo "$out" | grep -q "^background env"' "B: $out"
check 'echo "$out" | grep -q "^env yaw +15"' "E: $out"
check 'echo "$out" | grep -q "^running" && echo "$out" | grep -q "^paused"' "Space: $out"
check 'echo "$out" | grep -q "^screenshot displace-view-0.png" && [ -f "$T/displace-view-0.png" ]' "S: $out"
check 'echo "$out" | grep -q "^exit 0"' "Q did not quit cleanly: $out $(cat "$T/keys.err")"

# No display: one clear line, exit 1.
env -u DISPLAY -u WAYLAND_DISPLAY "$BIN" view --size 64x48 > /dev/null 2> "$T/err"
check '[ $? -eq 1 ] && [ "$(wc -l < "$T/err")" -eq 1 ]' "no display: $(cat "$T/err")"

finish test_view
