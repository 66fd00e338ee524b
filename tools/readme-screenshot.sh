#!/bin/sh
# The README's viewer picture (docs/images/viewer.png) from a real recording: records
# scenarios/cylinder.toml, opens it in the rerun viewer of rerun-sdk 0.36.3 on a virtual X
# display (Xvfb; Mesa's llvmpipe renders through Vulkan) and lets the viewer write its own
# screenshot (`rerun --screenshot-to`, 3200x1800), scaled to 1600x900.
#
# Needs: a release build, `pip install rerun-sdk==0.36.3`, and Debian's xvfb,
# mesa-vulkan-drivers and imagemagick. Usage: tools/readme-screenshot.sh [OUT.png]
set -eu
out=${1:-docs/images/viewer.png}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
./target/release/sdh2 run scenarios/cylinder.toml --save "$tmp/cylinder.rrd" >/dev/null
mkdir -p "$(dirname "$out")" "$tmp/xdg"
chmod 700 "$tmp/xdg"
# The screen is larger than the window so that Xvfb's pointer (at the screen's centre) is off
# the window and hovers nothing. rerun exits with a non-zero status after writing the
# screenshot; the file is the check.
XDG_RUNTIME_DIR="$tmp/xdg" WGPU_BACKEND=vulkan xvfb-run -a -s "-screen 0 3840x2160x24" \
    rerun --screenshot-to "$tmp/viewer.png" --window-size 1600x900 "$tmp/cylinder.rrd" \
    >"$tmp/viewer.log" 2>&1 || true
if [ ! -s "$tmp/viewer.png" ]; then
    echo "no screenshot; the viewer said:" >&2
    tail -20 "$tmp/viewer.log" >&2
    exit 1
fi
convert "$tmp/viewer.png" -resize 1600x900 -strip "$out"
echo "$out"
