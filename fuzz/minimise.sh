#!/usr/bin/env bash
# Minimise committed corpora by edges (what fuzz/run.sh does after a run):
#   fuzz/minimise.sh [target...]   (all when none given; needs the builds)
set -euo pipefail
cd "$(dirname "$0")/.."
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=($(ls fuzz/corpus))
fi
for t in "${targets[@]}"; do
  case "$t" in fmi_*) san=${SANITIZER:-address} ;; *) san=${SANITIZER:-none} ;; esac
  bin="fuzz/target/$san/x86_64-unknown-linux-gnu/release/$t"
  [ -x "$bin" ] || bin="fuzz/target/none/x86_64-unknown-linux-gnu/release/$t"
  min=$(mktemp -d)
  "$bin" -merge=1 -use_counters=0 "$min" "fuzz/corpus/$t" 2>&1 | grep -E 'MERGE-OUTER: [0-9]+ new files' || true
  rm -rf "fuzz/corpus/$t" && mv "$min" "fuzz/corpus/$t"
  echo "$t: $(ls fuzz/corpus/$t | wc -l) files, $(du -sb fuzz/corpus/$t | cut -f1) bytes"
done
