#!/bin/sh
# test_diskfull.sh DISPLACE - outputs on a full disk (a 1 MB tmpfs): a
# binary mesh whose size is known fails before writing ("No space left on
# device: N MB to write"), text and images fail when the disk fills with the
# same words, ffmpeg's failure is one line of ours, and nothing is left
# behind. Mounting needs root: skips (77)
# otherwise, unless DSP_REQUIRE_ALL is set (CI).
set -u
BIN=$1
. "$(dirname "$0")/lib.sh"
D="$T/tiny"
mkdir -p "$D"
if ! mount -t tmpfs -o size=1m tmpfs "$D" 2> /dev/null; then
    echo "SKIP: cannot mount a tmpfs (not root?)"
    [ -n "${DSP_REQUIRE_ALL:-}" ] && exit 1
    exit 77
fi
trap 'umount "$D" 2> /dev/null; rm -rf "$T"' EXIT

full() {   # full WHAT ARGS...: exit 1, one line with WHAT, nothing left on the disk
    what=$1; shift
    "$BIN" "$@" > /dev/null 2> "$T/err"
    rc=$?
    left=$(ls -A "$D")
    if [ $rc -ne 1 ] || [ "$(wc -l < "$T/err")" -ne 1 ] || ! grep -q "$what" "$T/err" || [ -n "$left" ]; then
        bad "$* -> exit $rc, $(cat "$T/err"), left: $left"
    else ok; fi
}
full "No space left on device: 6.5 MB to write" bake -q --grid 256x256 -o "$D/a.stl"
full "No space left on device: .* MB to write" bake -q --grid 300x300 -o "$D/a.ply"
full "No space left on device: .* MB to write" bake -q --grid 300x300 -o "$D/a.glb"
full "cannot write: No space left on device" bake -q --grid 512x512 -o "$D/a.obj"
full "cannot write: No space left on device" render --size 2000x2000 --height "$(dirname "$0")/../../shared/data/height-rock05-polyhaven-8bit.png" -o "$D/a.png"
full "cannot write: No space left on device" render --size 1500x1500 -o "$D/a.exr"
full "ffmpeg failed (No space left on device), nothing written" animate -q --size 1280x720 --duration 3 -o "$D/a.mp4"
"$BIN" bake -q --grid 64x64 -o "$D/fits.stl" && [ -s "$D/fits.stl" ] && ok || bad "a mesh that fits was not written"
finish test_diskfull
