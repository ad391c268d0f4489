#!/bin/bash
# Control-loop period of khepera-link against the virtual Khepera with the
# serial line's rate emulated (11 bits a byte at 8N2), at 9600 and 38400
# baud, beside the wire-time bound (bytes per cycle x 11 / baud) and, as the
# same-run baseline, the link with its sensor requests not pipelined.
# Usage: benches/khepera_link/run.sh [CYCLES_AT_9600]
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release -q -p khepera-link
bin=target/release/khepera-link
tmp=$(mktemp -d)
trap 'pkill -TERM -f "khepera-link simulate" 2>/dev/null || true; rm -rf "$tmp"' EXIT
n9600=${1:-60}
printf '| baud | mode | cycles | bytes/cycle | bound ms | period mean ms | p99 ms | period / bound |\n|---|---|---|---|---|---|---|---|\n'
for baud in 9600 38400; do
  cycles=$(( baud == 9600 ? n9600 : n9600 * 4 ))
  for mode in pipelined sequential; do
    "$bin" simulate --pty --lockstep --baud "$baud" > "$tmp/sim.out" 2>/dev/null &
    sim=$!
    for _ in $(seq 50); do grep -q '^pty' "$tmp/sim.out" 2>/dev/null && break; sleep 0.1; done
    pty=$(awk '/^pty/{print $2}' "$tmp/sim.out")
    extra=(); [ "$mode" = sequential ] && extra=(--no-pipeline)
    "$bin" "serial:$pty" --free-run --steps "$cycles" "${extra[@]}" --summary "$tmp/s.json" 2>/dev/null
    kill -TERM "$sim"; wait "$sim" 2>/dev/null || true
    python3 - "$tmp/s.json" "$baud" "$mode" "$cycles" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); baud = int(sys.argv[2])
b = s["bytes_per_cycle"]; bound = b * 11 / baud; p = s["period"]
print(f"| {baud} | {sys.argv[3]} | {sys.argv[4]} | {b:.1f} | {bound*1e3:.1f} | {p['mean']*1e3:.1f} | {p['p99']*1e3:.1f} | {p['mean']/bound:.3f} |")
PY
  done
done
