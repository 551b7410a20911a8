#!/bin/sh
# test_animate.sh DISPLACE MAKE_WAV - `displace animate`: frame k equals
# `render --time t` bit for bit; ranges 0-9 + 10-19 equal 0-19; video round
# trips checked by ffprobe; SIGINT leaves valid frames and no corrupt video;
# bad animate options.
set -u
BIN=$1
MAKE_WAV=$2
. "$(dirname "$0")/lib.sh"

"$MAKE_WAV" "$T/beat.wav" || bad "make_wav"
OPTS="--size 96x64 --fps 10 --duration 2 --rotate 0,0,0:20,40,0 --env-yaw 0:90 --fade"

# Frame k of animate is render --time k/10, byte for byte (PNG files).
"$BIN" animate $OPTS --pulse 90 -o "$T/a/%03d.png" 2> "$T/err" || bad "animate: $(cat "$T/err")"
check '[ "$(ls "$T/a" | wc -l)" -eq 20 ]' "20 frames expected, got $(ls "$T/a" | wc -l)"
for k in 0 3 10 19; do
    t=$(awk "BEGIN { printf \"%.1f\", $k / 10 }")
    "$BIN" render $OPTS --pulse 90 --time "$t" -o "$T/r$k.png" 2> "$T/err" || bad "render: $(cat "$T/err")"
    f=$(printf "%s/a/%03d.png" "$T" "$k")
    check 'cmp -s "$T/r$k.png" "$f"' "frame $k differs from render --time $t"
done
# The same with the audio pulse.
"$BIN" animate $OPTS --pulse-audio "$T/beat.wav" --frames 4-6 -o "$T/w/%03d.png" 2> "$T/err" || bad "audio: $(cat "$T/err")"
"$BIN" render $OPTS --pulse-audio "$T/beat.wav" --time 0.5 -o "$T/w5.png"
check 'cmp -s "$T/w5.png" "$T/w/005.png"' "audio frame 5 differs from render --time 0.5"
# ...and the pulse does something: the same time without the audio differs
# (frames 4 and 6 would differ anyway, by the camera's path)
"$BIN" render $OPTS --time 0.5 -o "$T/n5.png"
check '! cmp -s "$T/n5.png" "$T/w5.png"' "audio pulse changes nothing at t = 0.5"

# Ranges: 0-9 and 10-19 make the same files as 0-19.
"$BIN" animate $OPTS --pulse 90 --frames 0-9 -o "$T/b/%03d.png" 2>/dev/null
"$BIN" animate $OPTS --pulse 90 --frames 10-19 -o "$T/b/%03d.png" 2>/dev/null
same=1
for f in "$T"/a/*.png; do cmp -s "$f" "$T/b/$(basename "$f")" || same=0; done
check '[ "$same" -eq 1 ] && [ "$(ls "$T/b" | wc -l)" -eq 20 ]' "ranges 0-9 + 10-19 differ from 0-19"

# Videos: frame count, size and codec by ffprobe.
if command -v ffprobe > /dev/null; then
    for ext in mp4 webm gif; do
        "$BIN" animate --size 96x64 --fps 10 --duration 1.2 -o "$T/v.$ext" 2> "$T/err" || bad "$ext: $(cat "$T/err")"
        info=$(ffprobe -v error -select_streams v:0 -count_frames \
               -show_entries stream=codec_name,width,height,nb_read_frames -of csv=p=0 "$T/v.$ext")
        case $ext in mp4) want="h264,96,64,12" ;; webm) want="vp9,96,64,12" ;; gif) want="gif,96,64,12" ;; esac
        check '[ "$info" = "$want" ]' "$ext: ffprobe says '$info', want '$want'"
    done
    check '[ -z "$(ls "$T" | grep tmp)" ]' "temporary video files left behind"

    # --pulse-audio: mp4 and webm carry the audio, as long as the video; with
    # no --duration the animation lasts as long as the audio (4 s here).
    for ext in mp4 webm; do
        "$BIN" animate --quiet --size 96x64 --fps 12 --pulse-audio "$T/beat.wav" -o "$T/a.$ext" 2> "$T/err"
        check '[ $? -eq 0 ]' "animate with audio to $ext: $(cat "$T/err")"
        streams=$(ffprobe -v error -show_entries stream=codec_type -of csv=p=0 "$T/a.$ext" | sort | tr '\n' ' ')
        check '[ "$streams" = "audio video " ]' "$ext with audio has streams: $streams"
        vframes=$(ffprobe -v error -select_streams v:0 -count_frames -show_entries stream=nb_read_frames -of csv=p=0 "$T/a.$ext")
        check '[ "$vframes" = 48 ]' "$ext with audio: $vframes video frames, want 48 (4 s of audio at 12 fps)"
        adur=$(ffprobe -v error -select_streams a:0 -show_entries packet=pts_time -of csv=p=0 "$T/a.$ext" | tr -d , | grep . | tail -1)
        check 'awk -v d="$adur" "BEGIN { exit !(d > 3.8 && d < 4.1) }"' "$ext audio ends at $adur s, want about 4"
    done
    # SIGINT and SIGHUP: frames written so far are complete PNGs, no
    # temporary file stays, the status is 128 + the signal.
    for sig in INT:130 HUP:129; do
        d="$T/${sig%:*}"
        mkdir -p "$d"
        "$BIN" animate --size 320x240 --fps 30 --duration 60 -o "$d/%04d.png" 2>/dev/null &
        pid=$!
        n=0
        while [ "$(ls "$d" 2>/dev/null | grep -c 'png$')" -lt 5 ] && [ $n -lt 200 ]; do sleep 0.05; n=$((n + 1)); done
        kill -"${sig%:*}" $pid
        wait $pid
        rc=$?
        check '[ "$rc" -eq "${sig#*:}" ]' "SIG${sig%:*} exit status $rc, want ${sig#*:}"
        good=1
        for f in "$d"/*; do
            case $f in *.png) "$BIN" render --size 8x8 --height "$f" -o "$T/chk.png" 2>/dev/null || good=0 ;; *) good=0 ;; esac
        done
        check '[ "$good" -eq 1 ]' "SIG${sig%:*}: an interrupted frame is not a valid PNG, or a temporary file stayed"
    done
    "$BIN" animate --size 320x240 --fps 30 --duration 60 -o "$T/s.mp4" 2>/dev/null &
    pid=$!
    sleep 1
    kill -INT $pid
    wait $pid
    rc=$?
    check '[ "$rc" -eq 130 ]' "SIGINT (video) exit status $rc"
    if [ -e "$T/s.mp4" ]; then
        frames=$(ffprobe -v error -count_frames -show_entries stream=nb_read_frames -of csv=p=0 "$T/s.mp4")
        check '[ "$frames" -gt 0 ]' "interrupted video is not valid ($frames frames)"
    else
        ok
    fi
    check '[ -z "$(ls "$T" | grep tmp)" ]' "interrupted video left a temporary file"
else
    bad "ffprobe not found: the video cases need ffmpeg (apt-get install ffmpeg)"
fi

# Bad options.
for args in "-o $T/x.png --duration 1" "-o $T/x.mp4" "-o $T/x.avi --duration 1" "-o $T/%d%d.png --duration 1" \
            "-o $T/x.mp4 --duration 1 --size 95x64" "-o $T/x/%d.png --duration 1 --frames 5-99" \
            "-o $T/x/%d.png --duration 1 --fps 0" "-o $T/x/%d.png --duration 1 --time 3" \
            "-o $T/x/%d.png --duration 1 --pulse 0" "-o $T/x/%d.png --duration -1" \
            "-o $T/x/%d.png --duration 1 --rotate 1,2:3" "-o $T/x/%d.png --duration 1 --frames 9-3"; do
    "$BIN" animate $args > /dev/null 2> "$T/err"
    rc=$?
    check '[ "$rc" -eq 2 ] && [ "$(wc -l < "$T/err")" -eq 1 ]' "animate $args -> exit $rc: $(cat "$T/err")"
done
"$BIN" render --fade -o "$T/y.png" 2> /dev/null
check '[ $? -eq 2 ]' "render --fade without --duration accepted"
"$BIN" animate --duration 1 --pulse-audio /nonexistent.wav -o "$T/z/%d.png" 2> "$T/err"
check '[ $? -eq 1 ] && [ ! -e "$T/z" ]' "missing WAV: $(cat "$T/err")"
PATH=/nonexistent "$BIN" animate --duration 1 -o "$T/np.mp4" 2> "$T/err"
check '[ $? -eq 1 ] && [ ! -e "$T/np.mp4" ] && grep -q ffmpeg "$T/err"' "no ffmpeg: $(cat "$T/err")"

finish test_animate
