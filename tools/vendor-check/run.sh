#!/bin/sh
# Developer check: the virtual SDH2 (`sdh2 emulate`) against the vendor's SDHLibrary-CPP.
#
#   SDH_VENDOR_DIR=/path/to/schunk_sdh/common tools/vendor-check/run.sh [CONNECTIONS] [SDH2]
#
# SDH_VENDOR_DIR must hold include/schunk_sdh/*.h and lib/x86_64/libSDHLibrary-CPP.so (the
# prebuilt 0.0.2.6 in ipa320/schunk_modular_robotics, folder schunk_sdh/common, is what this
# was written against). Nothing of the library is in this repository; CI cannot fetch it, so
# without it this script says so and succeeds. SDH2 defaults to target/release/sdh2.
set -u
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
dir=${SDH_VENDOR_DIR:-}
inc="$dir/include/schunk_sdh"
lib="$dir/lib/x86_64"
if [ -z "$dir" ] || [ ! -f "$lib/libSDHLibrary-CPP.so" ] || [ ! -f "$inc/sdh.h" ]; then
    echo "skipped: vendor library not found at ${dir:-<SDH_VENDOR_DIR not set>}"
    exit 0
fi
connections=${1:-100}
sdh2=${2:-$root/target/release/sdh2}
if [ ! -x "$sdh2" ]; then
    echo "error: $sdh2 not found (cargo build --release first)" >&2
    exit 2
fi
work=$(mktemp -d)
emu_pid=
cleanup() {
    [ -n "$emu_pid" ] && kill "$emu_pid" 2>/dev/null
    rm -rf "$work"
}
trap cleanup EXIT INT TERM

cc -c "$here/peak_can_stubs.c" -o "$work/stubs.o" || exit 2
g++ -std=gnu++98 -D_GLIBCXX_USE_CXX11_ABI=0 -DOSNAME_LINUX=1 -O1 -w -I"$inc" \
    "$here/vendor_check.cpp" "$work/stubs.o" -L"$lib" -lSDHLibrary-CPP \
    -Wl,-rpath,"$lib" -o "$work/vendor_check" || exit 2

"$sdh2" emulate --listen 127.0.0.1 --sdh-port 0 --dsa-port 0 --pty >"$work/emulate.log" 2>&1 &
emu_pid=$!
# The address line appears once both controllers answer.
i=0
while ! grep -q "pseudo-terminals:" "$work/emulate.log" 2>/dev/null; do
    i=$((i + 1))
    if [ $i -gt 300 ] || ! kill -0 "$emu_pid" 2>/dev/null; then
        echo "error: sdh2 emulate did not come up:" >&2
        cat "$work/emulate.log" >&2
        exit 2
    fi
    sleep 0.1
done
port=$(sed -n 's/.*joint controller on [0-9.]*:\([0-9]*\),.*/\1/p' "$work/emulate.log")
pts=$(sed -n 's/.*--tactile-port \/dev\/pts\/\([0-9]*\).*/\1/p' "$work/emulate.log")
sdh_pts=$(sed -n 's/.*--port \/dev\/pts\/\([0-9]*\) .*/\1/p' "$work/emulate.log")
echo "sdh2 emulate: joint controller on port $port and /dev/pts/$sdh_pts, tactile controller on /dev/pts/$pts"
"$work/vendor_check" 127.0.0.1 "$port" "$pts" "$connections" "$sdh_pts"
rc=$?
kill -INT "$emu_pid" 2>/dev/null
wait "$emu_pid" 2>/dev/null
emu_pid=
sed -n '/^received/,$p' "$work/emulate.log"
exit $rc
