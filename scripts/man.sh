#!/bin/sh
# man.sh DISPLACE OUTDIR - the man pages, made from the program's own --help
# (so a page says what the program does): displace.1 and displace-CMD.1.
set -eu
BIN=$1
OUT=$2
mkdir -p "$OUT"
version=$("$BIN" --version | head -1 | cut -d' ' -f2)
page() {   # page NAME SUMMARY TEXT-COMMAND...
    name=$1; summary=$2; shift 2
    upper=$(echo "$name" | tr a-z A-Z)
    "$@" > "$OUT/$name.txt"
    synopsis=$(grep -m1 '^Usage:' "$OUT/$name.txt" | sed 's/^Usage: *//')
    {
        printf '.TH %s 1 "" "displace %s" "User Commands"\n.SH NAME\n%s \\- %s\n' "$upper" "$version" "$name" "$summary"
        printf '.SH SYNOPSIS\n.nf\n%s\n.fi\n.SH DESCRIPTION\n.nf\n' "$synopsis"
        # verbatim: backslashes escaped, no line may start a request
        grep -v '^Usage:' "$OUT/$name.txt" | sed 's/\\/\\e/g; s/^\([.'"'"']\)/\\\&\1/'
        printf '.fi\n.SH SEE ALSO\ndisplace(1), displace-render(1), displace-animate(1), displace-view(1),\n'
        printf 'displace-bake(1), displace-bench(1)\n'
    } > "$OUT/$name.1"
    rm -f "$OUT/$name.txt"
}
page displace "displacement mapping: the effect rendered, animated, viewed, baked to meshes" "$BIN" --help
page displace-render "render one frame of the effect to a PNG" "$BIN" render --help
page displace-animate "the effect in motion: PNG frames or a video" "$BIN" animate --help
page displace-view "the effect in a window, in real time" "$BIN" view --help
page displace-bake "the displaced surface, or a lean mesh of a height map, as a mesh file" "$BIN" bake --help
page displace-bench "time the renderer" "$BIN" bench --help
