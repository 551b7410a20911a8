#!/bin/sh
# test_hostile.sh DISPLACE MAKE_WAV LISTEN - names and files chosen to hurt,
# a case or more for each class of the third adversarial round:
#   - ffmpeg sees only our own files: an output or audio name that reads as
#     a protocol (tcp://, file:, pipe:, concat:) or an option (-y) is a
#     plain file name, nothing connects to a local listener, and the
#     soundtrack is the file the pulse was read from;
#   - no output replaces an input: frame patterns, names with %, the scene
#     file, a glTF's external buffer, an OBJ's mtllib, a hard link;
#   - names at their limits: a 250-byte name is written, a 700-byte path
#     keeps its cause, a frame pattern's width is bounded;
#   - process limits and numbers: ulimit -f, blanks around a value;
#   - files a mesh names: a FIFO as mtllib is refused, not waited on; a
#     glTF whose buffers are gigabytes is refused before it is read.
set -u
BIN=$1
MAKE_WAV=$2
LISTEN=$3
. "$(dirname "$0")/lib.sh"
cd "$T" || exit 1
command -v ffprobe > /dev/null || { bad "ffprobe not found (apt-get install ffmpeg)"; finish test_hostile; exit 1; }

# frames FILE: the video frames ffprobe counts, "" when it is not a video
# (ffprobe too reads tcp://... as a protocol: it is given file:NAME).
frames() { ffprobe -v error -select_streams v:0 -count_frames -show_entries stream=nb_read_frames -of csv=p=0 "file:$1" 2>/dev/null; }
# one_line CODE: the last command's status was CODE with one line on stderr.
one_line() { [ "$rc" -eq "$1" ] && [ "$(wc -l < err)" -eq 1 ]; }

# ---- ffmpeg: protocols and options in our names --------------------------
"$LISTEN" port 6 > listened &
lpid=$!
n=0; while [ ! -s port ] && [ $n -lt 100 ]; do sleep 0.05; n=$((n + 1)); done
P=$(cat port)
mkdir -p "tcp://127.0.0.1:$P" "tcp:/127.0.0.1:$P"
"$MAKE_WAV" beat.wav
cp beat.wav "tcp://127.0.0.1:$P/b.wav"
"$BIN" animate --size 32x32 --duration 0.3 -o "tcp://127.0.0.1:$P/a.gif" 2> err
rc=$?
check '[ $rc -eq 0 ] && [ "$(frames "tcp://127.0.0.1:$P/a.gif")" = 9 ]' "-o tcp://...: exit $rc, $(cat err)"
"$BIN" animate --size 32x32 --duration 0.3 --pulse-audio "tcp://127.0.0.1:$P/b.wav" -o "tcp://127.0.0.1:$P/a.mp4" 2> err
rc=$?
check '[ $rc -eq 0 ] && [ "$(frames "tcp://127.0.0.1:$P/a.mp4")" = 9 ]' "--pulse-audio tcp://...: exit $rc, $(cat err)"
printf '{"pulse-audio": "tcp://127.0.0.1:%s/b.wav", "duration": 0.3, "size": "32x32"}' "$P" > s.json
"$BIN" animate --scene s.json -o "tcp:/127.0.0.1:$P/s.webm" 2> err
rc=$?
check '[ $rc -eq 0 ] && [ "$(frames "tcp:/127.0.0.1:$P/s.webm")" = 9 ]' "scene file with a tcp: audio: exit $rc, $(cat err)"
wait $lpid
lrc=$?
check '[ $lrc -eq 0 ] && [ ! -s listened ]' "ffmpeg connected to the local listener (listen: $lrc $(cat listened))"
for name in file:a.gif pipe:1.gif -y.gif concat:x.gif 'a|b.gif' 'subfile,,0,10,:x.gif'; do
    "$BIN" animate --size 32x32 --duration 0.3 -o "./$name" > out 2> err
    rc=$?
    f=$(frames "./$name")
    check '[ $rc -eq 0 ] && [ "$f" = 9 ] && [ ! -s out ]' "-o $name: exit $rc, $f frames, $(wc -c < out) bytes on stdout: $(cat err)"
done
check '[ -z "$(ls -a . "tcp://127.0.0.1:$P" | grep tmp)" ]' "a temporary video stayed: $(ls -a . | grep tmp)"
# The soundtrack is the file the pulse follows: with "file:c.wav" (2 s)
# beside "c.wav" (4 s), the video of --pulse-audio file:c.wav lasts 2 s.
cp beat.wav c.wav
ffmpeg -v error -f lavfi -i anullsrc=r=22050:cl=mono -t 2 -y "file:$T/file:c.wav"
"$BIN" animate --size 32x32 --fps 10 --pulse-audio "file:c.wav" -o av.mp4 2> err
adur=$(ffprobe -v error -select_streams a:0 -show_entries stream=duration -of csv=p=0 file:av.mp4)
check '[ "$(frames av.mp4)" = 20 ] && awk -v d="$adur" "BEGIN { exit !(d > 1.9 && d < 2.1) }"' \
    "--pulse-audio file:c.wav: $(frames av.mp4) frames, audio $adur s, want 20 and 2 s: $(cat err)"

# ---- no output replaces an input ------------------------------------------
"$BIN" render --size 16x16 -o f0.png
cp f0.png f0.keep
"$BIN" animate --size 16x16 --duration 0.1 --height f0.png -o 'f%d.png' 2> err
rc=$?
check 'one_line 2 && cmp -s f0.png f0.keep && [ ! -e f1.png ]' "animate --height f0.png -o f%d.png: exit $rc, $(cat err)"
mkdir -p seq && cp f0.png seq/x0007.png && cp f0.png seq/x0007.keep
"$BIN" animate --size 16x16 --fps 10 --duration 1 --frames 5-9 --logo seq/x0007.png -o 'seq/x%04d.png' 2> err
rc=$?
check 'one_line 2 && cmp -s seq/x0007.png seq/x0007.keep && [ ! -e seq/x0005.png ]' "frame 7 of x%04d.png is the logo: exit $rc, $(cat err)"
cp f0.png 'p%d.png'
"$BIN" render --size 16x16 --env 'p%d.png' -o 'p%d.png' 2> err
rc=$?
check 'one_line 2 && cmp -s "p%d.png" f0.keep' "render --env p%d.png -o p%d.png: exit $rc, $(cat err)"
ln f0.png hard.png
"$BIN" render --size 16x16 --height f0.png -o hard.png 2> err
rc=$?
check 'one_line 2 && cmp -s hard.png f0.keep' "a hard link of the height map as -o: exit $rc, $(cat err)"
printf '{"size": "16x16"}' > scene.png
cp scene.png scene.keep
"$BIN" render --scene scene.png -o scene.png 2> err
rc=$?
check 'one_line 2 && cmp -s scene.png scene.keep' "-o the --scene file: exit $rc, $(cat err)"
# a glTF's external buffer, and an OBJ's material library
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n' > tri.obj
printf 'mtllib lib.obj\nusemtl m\n' | cat - tri.obj > usesmtl.obj
printf 'newmtl m\nKd 1 0 0\n' > lib.obj
cp lib.obj lib.keep
"$BIN" bake --mesh usesmtl.obj -o lib.obj 2> err
rc=$?
check 'one_line 2 && cmp -s lib.obj lib.keep' "bake -o the OBJ's mtllib: exit $rc, $(cat err)"
"$BIN" bake --mesh tri.obj -o tri.glb > /dev/null 2> err && "$BIN" bake --mesh tri.obj -o buf.stl > /dev/null 2> err
# tri.glb's one buffer (the BIN chunk) as an external file buf.stl
json_len=$(od -An -tu4 -j12 -N4 tri.glb | tr -d ' ')
dd if=tri.glb of=ext.json bs=1 skip=20 count="$json_len" 2>/dev/null
bin_len=$(od -An -tu4 -j$((20 + json_len)) -N4 tri.glb | tr -d ' ')
dd if=tri.glb of=buf.stl bs=1 skip=$((28 + json_len)) count="$bin_len" 2>/dev/null
sed 's/"buffers":\[{/"buffers":[{"uri":"buf.stl",/' ext.json > ext.gltf
cp buf.stl buf.keep
"$BIN" bake --mesh ext.gltf -o ext.obj > /dev/null 2> err
check '[ $? -eq 0 ]' "the glTF with an external buffer does not load: $(cat err)"
"$BIN" bake --mesh ext.gltf -o buf.stl 2> err
rc=$?
check 'one_line 2 && cmp -s buf.stl buf.keep' "bake -o the glTF's external buffer: exit $rc, $(cat err)"

# ---- names at their limits -------------------------------------------------
long=$(printf 'n%.0s' $(seq 246)).png   # 250 bytes: the longest name plus a temporary suffix is over 255
"$BIN" render --size 16x16 -o "$long" 2> err
check '[ $? -eq 0 ] && [ -s "$long" ] && [ -z "$(ls -a | grep displace.tmp)" ]' "a 250-byte name: $(cat err)"
"$BIN" animate --size 16x16 --duration 0.3 -o "$(printf 'v%.0s' $(seq 247)).gif" 2> err
check '[ $? -eq 0 ] && [ "$(frames "$(printf 'v%.0s' $(seq 247)).gif")" = 9 ]' "a 251-byte video name: $(cat err)"
deep=$(printf 'd%.0s/' $(seq 350))missing.png   # 711 bytes
"$BIN" render --size 16x16 --height "$deep" -o x.png 2> err
rc=$?
check 'one_line 1 && grep -q "No such file or directory" err' "a 711-byte path lost its cause: $(cat err)"
for pat in 'w/%99999d.png' 'w/%100d.png' 'w/%n.png' 'w/%s.png' 'w/%d%d.png' 'w/%ld.png'; do
    "$BIN" animate --size 16x16 --duration 0.1 -o "$pat" 2> err
    rc=$?
    check 'one_line 2 && [ "$(wc -c < err)" -lt 300 ] && [ ! -e w ]' "-o $pat: exit $rc, $(wc -c < err) bytes: $(head -c 200 err)"
done

# ---- process limits and numbers --------------------------------------------
(ulimit -f 8; "$BIN" render --size 512x512 -o big.png 2> err)
rc=$?
check 'one_line 1 && grep -q "file size limit exceeded" err && [ -z "$(ls -a | grep big.png)" ]' \
    "ulimit -f: exit $rc, $(cat err), left: $(ls -a | grep big)"
for arg in "--strength= 0.05" "--strength=0.05 " "--threads= 2" "--size= 16x16" "--material=1, 1,1" \
           "--size=16x 16" "--fov=	60"; do
    "$BIN" render --size 16x16 "$arg" -o blank.png 2> err
    rc=$?
    check 'one_line 2 && [ ! -e blank.png ]' "render $arg: exit $rc, $(cat err)"
done
"$BIN" animate --size 16x16 --duration 1 --frames " 2-3" -o 'fr/%d.png' 2> err
rc=$?
check 'one_line 2' "--frames ' 2-3': exit $rc"

# ---- files a mesh names --------------------------------------------------------
mkfifo pipe.mtl
printf 'mtllib pipe.mtl\n' | cat - tri.obj > fifo.obj
timeout 20 "$BIN" bake --mesh fifo.obj -o fifo.ply > /dev/null 2> err
rc=$?
check '[ $rc -ne 124 ] && [ $rc -le 2 ]' "an mtllib FIFO: exit $rc (124: it hung), $(cat err)"
truncate -s 3900000000 huge.bin 2>/dev/null || dd if=/dev/zero of=huge.bin bs=1 count=0 seek=3900000000 2>/dev/null
sed 's/"buffers":\[{"uri":"buf.stl","byteLength":[0-9]*/"buffers":[{"uri":"huge.bin","byteLength":3900000000/' ext.gltf > huge.gltf
start=$(date +%s)
timeout 60 "$BIN" bake --mesh huge.gltf -o huge.ply 2> err
rc=$?
check 'one_line 1 && [ $(($(date +%s) - start)) -lt 10 ] && grep -q "MB" err && [ ! -e huge.ply ]' \
    "a glTF naming 3.9 GB of buffer: exit $rc in $(($(date +%s) - start)) s: $(cat err)"

finish test_hostile
