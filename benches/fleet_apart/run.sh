#!/bin/bash
# One service at ROBOTS robots beside the plain zenoh echo, each in a process
# of its own as deployed (`operant-zenoh serve`, the example `fleet` with
# ECHO_LISTEN), the robots in a third (the example `fleet` with
# FLEET_CONNECT), zenoh's defaults in every process; ROUNDS rounds, service
# then echo, one line each, and the ratios of the bars (p50 at most 1.3
# times the echo's, p99 at most 1.5 times, no loss).
# Usage: benches/fleet_apart/run.sh [ROUNDS] [ROBOTS]
set -euo pipefail
cd "$(dirname "$0")/../.."
rounds=${1:-6}
robots=${2:-1000}
cargo build --release -q -p operant-zenoh --features bench-examples --bin operant-zenoh --example fleet
exe=target/release/operant-zenoh
fleet=target/release/examples/fleet
tmp=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill "$pid" 2>/dev/null; rm -rf "$tmp"' EXIT
unset ZENOH_RUNTIME
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
# Starts one side at a free port, runs the robots against it (their last
# line into $tmp/SIDE.out), stops it.
measure() {
  local port; port=$(free_port)
  if [ "$1" = service ]; then
    "$exe" --listen "tcp/127.0.0.1:$port" serve --watchdog 60 > "$tmp/side.log" 2>&1 &
  else
    ECHO_LISTEN="tcp/127.0.0.1:$port" "$fleet" > "$tmp/side.log" 2>&1 &
  fi
  pid=$!
  sleep 1
  local echo=0; [ "$1" = echo ] && echo=1
  ECHO=$echo PROBE_S=2 FLEET_CONNECT="tcp/127.0.0.1:$port" timeout 200 "$fleet" "$robots" 20 10 2 2>/dev/null |
    tail -1 > "$tmp/$1.out"
  kill -TERM "$pid"; wait "$pid" 2>/dev/null || true
  pid=
}
for r in $(seq "$rounds"); do
  measure service; measure echo
  s=$(cat "$tmp/service.out"); e=$(cat "$tmp/echo.out")
  echo "round $r service: ${s#*sessions: }"
  echo "round $r echo:    ${e#*sessions: }"
  python3 - "$s" "$e" <<'PY'
import re, sys
def q(line, k): return float(re.search(k + r" ([0-9.]+) ms", line).group(1))
def lost(line): return int(re.search(r"([0-9]+) lost", line).group(1))
s, e = sys.argv[1], sys.argv[2]
p50, p99 = q(s, "p50") / q(e, "p50"), q(s, "p99") / q(e, "p99")
ok = p50 <= 1.3 and p99 <= 1.5 and lost(s) == 0
print(f"  p50 ratio {p50:.2f}, p99 ratio {p99:.2f}, service lost {lost(s)}, echo lost {lost(e)}: {'bars met' if ok else 'bars missed'}")
PY
done
