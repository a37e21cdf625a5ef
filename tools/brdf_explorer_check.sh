#!/usr/bin/env bash
# Open every .brdf file in the real BRDF Explorer, headless, and report what it says.
#
#   tools/brdf_explorer_check.sh BRDF_EXPLORER_BUILD_DIR [FILE.brdf ...]   (default: brdfs/*.brdf)
#
# BRDF_EXPLORER_BUILD_DIR is the `src/` folder of a BRDF Explorer build (the one with
# brdf/brdf, data/ and shaderTemplates/; build it from github.com/wdas/brdf with
# Debian's qtbase5-dev qt5-qmake libqt5opengl5-dev zlib1g-dev and `make -j2`). Needs
# xvfb and imagemagick. Each file runs alone under Xvfb on Mesa (LIBGL_ALWAYS_SOFTWARE);
# BRDF Explorer prints shader compile errors on stdout and refuses a bad file silently
# (an empty parameter panel), so the script reports any "error" line and saves a
# screenshot per file (OUT, default brdfx-out/brdf-explorer/) to look at.
set -euo pipefail
build="${1:?usage: tools/brdf_explorer_check.sh BRDF_EXPLORER_BUILD_DIR [FILE.brdf ...]}"
shift
here="$(cd "$(dirname "$0")/.." && pwd)"
files=("$@")
[ ${#files[@]} -gt 0 ] || files=("$here"/brdfs/*.brdf)
out="${OUT:-$here/brdfx-out/brdf-explorer}"
mkdir -p "$out"
display=:77
status=0
for f in "${files[@]}"; do
    f="$(cd "$(dirname "$f")" && pwd)/$(basename "$f")"
    name="$(basename "$f" .brdf)"
    Xvfb "$display" -screen 0 1600x1000x24 -nolisten tcp >/dev/null 2>&1 &
    xpid=$!
    sleep 1.5
    # stdbuf: BRDF Explorer printf()s its compile errors; unbuffered, they survive the kill
    (cd "$build" && exec env DISPLAY="$display" LIBGL_ALWAYS_SOFTWARE=1 \
        stdbuf -oL -eL ./brdf/brdf "$f" >"$out/$name.log" 2>&1) &
    bpid=$!
    sleep "${WAIT:-8}"
    if kill -0 "$bpid" 2>/dev/null; then alive=yes; else alive=no; status=1; fi
    DISPLAY="$display" import -window root "$out/$name.png"
    kill "$bpid" 2>/dev/null || true
    wait "$bpid" 2>/dev/null || true
    kill "$xpid"; wait "$xpid" 2>/dev/null || true
    errors=$(grep -ci "error" "$out/$name.log" || true)
    [ "$errors" -eq 0 ] || status=1
    echo "$name: running=$alive error_lines=$errors screenshot=$out/$name.png"
done
exit $status
