#!/usr/bin/env bash
# Run fuzz targets for RUNS executions each (default 10^7) with libFuzzer's
# limits (no input over 1 s, no allocation or RSS over 2 GB), then minimise
# each corpus (by edges). Prints one line per target: executions, edges covered
# (libFuzzer's cov), features (ft), corpus size. Usage:
#   fuzz/run.sh [target...]        (all targets when none given)
# SANITIZER=address for the FMI targets (unsafe code), none for the rest
# unless set. Needs the nightly toolchain and cargo-fuzz.
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${RUNS:-10000000}
# A wall-clock bound too, for runs that cannot reach RUNS in the time there is.
TIME=${TIME:-0}
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=($(sed -n 's/^name = "\(.*\)"$/\1/p' fuzz/Cargo.toml | grep -v operant-fuzz))
fi
mkdir -p fuzz/logs
for t in "${targets[@]}"; do
  case "$t" in
    fmi_*) san=${SANITIZER:-address} ;;
    *) san=${SANITIZER:-none} ;;
  esac
  # Room for the largest seeds (states, DBC files, Params) where they are
  # the input; short streams elsewhere, where length only slows a run.
  case "$t" in
    fmi_deserialize | dbc | snapshot | params) max_len=8192 ;;
    zenoh_sense | fmi_calls) max_len=512 ;;
    *) max_len=1024 ;;
  esac
  log=fuzz/logs/$t.log
  result=ok
  if ! cargo +nightly fuzz run -s "$san" --target-dir "fuzz/target/$san" "$t" -- \
    -runs="$RUNS" -max_total_time="$TIME" -timeout=1 -rss_limit_mb=2048 -malloc_limit_mb=2048 \
    -max_len="$max_len" -print_final_stats=1 >"$log" 2>&1; then
    result="FAILED (see $log and fuzz/artifacts/$t/)"
  fi
  # Minimise: the smallest set of inputs that keeps every edge reached
  # (edges only, not hit counts: a tenth of the files of `cargo fuzz cmin`).
  bin="fuzz/target/$san/x86_64-unknown-linux-gnu/release/$t"
  min=$(mktemp -d)
  "$bin" -merge=1 -use_counters=0 "$min" "fuzz/corpus/$t" >>"$log" 2>&1
  rm -rf "fuzz/corpus/$t" && mv "$min" "fuzz/corpus/$t"
  done_line=$(grep -E '^#[0-9]+.*DONE' "$log" | tail -1 || true)
  n=$(grep -E '^stat::number_of_executed_units' "$log" | tail -1 | awk '{print $2}' || true)
  files=$(ls "fuzz/corpus/$t" | wc -l)
  echo "$t $result sanitizer=$san max_len=$max_len executions=$n corpus_files=$files $(echo "$done_line" | grep -oE 'cov: [0-9]+ ft: [0-9]+')"
done
