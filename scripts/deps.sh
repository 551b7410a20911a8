#!/bin/sh
# Installs the Debian packages the build and tests need, when missing.
# Runs apt-get as root (or through sudo); says what to install otherwise.
set -e
PKGS="gcc make cmake pkg-config libpng-dev libjpeg62-turbo-dev zlib1g-dev libsndfile1-dev ffmpeg
      libassimp-dev libmeshoptimizer-dev libtiff-dev libopenexr-dev libcjson-dev libxxhash-dev libgdal-dev gdal-bin
      clang libclang-rt-14-dev libepoxy-dev libegl-dev libegl-mesa0 libgl1-mesa-dri
      libsdl2-dev libsdl2-ttf-dev fonts-dejavu-core xvfb xauth xdotool
      emscripten nodejs chromium python3 netpbm"
missing=""
for p in $PKGS; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
echo "deps: installing$missing"
if [ "$(id -u)" = 0 ]; then SUDO=""; elif command -v sudo >/dev/null; then SUDO="sudo"; else
    echo "deps: please install as root:$missing" >&2; exit 1; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq || true
$SUDO apt-get install -y -qq --no-install-recommends $missing
