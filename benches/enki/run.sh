#!/usr/bin/env bash
# Build and run the Enki reference harness if Debian's libenki-dev is
# installed (apt-get install libenki-dev); otherwise say so and exit 0.
# Usage: benches/enki/run.sh [steps]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$here/../.."
if [[ ! -f /usr/include/enki/PhysicalEngine.h ]]; then
    echo "enki: skipped, libenki-dev is not installed"
    exit 0
fi
bin="${CARGO_TARGET_DIR:-$root/target}/enki_khepera_braitenberg"
mkdir -p "$(dirname "$bin")"
g++ -O2 -o "$bin" "$here/khepera_braitenberg.cpp" -lenki
# The arena's cylinders, from the same TOML the Rust benchmark uses.
awk '/^\[\[circle\]\]/{c=1} c&&/^x =/{x=$3} c&&/^y =/{y=$3} c&&/^r =/{print x, y, $3; c=0}' \
    "$root/scenarios/khepera_enki_bench.toml" | "$bin" "${1:-200000}"
