#!/usr/bin/env bash
# The third-party part of the clone's target/ kept once per machine, as CI
# caches of Rust projects keep it: `restore` copies it into an empty
# target/ before the build, `save` copies target/ back after a passing run
# less this workspace's own packages, which every clone compiles itself.
# Keyed by the rustc version; cargo's fingerprints decide what is fresh,
# so an entry that does not match (other features, a changed Cargo.lock)
# is simply compiled again. A cache over OPERANT_TARGET_CACHE_GB (12) is dropped and made
# anew, so crates no longer in Cargo.lock do not pile up.
# Usage: tests/target_cache.sh restore|save CACHE_DIR
set -euo pipefail
cd "$(dirname "$0")/.."
op="$1"
key=$(rustc -vV | sha256sum | cut -c1-16)
cache="$2/target-$key"
target="${CARGO_TARGET_DIR:-target}"
max_gb="${OPERANT_TARGET_CACHE_GB:-12}"

case "$op" in
  restore)
    if [ -d "$cache" ] && [ ! -e "$target/debug" ]; then
      mkdir -p "$target"
      cp -a "$cache/." "$target/"
      echo "target/ seeded from $cache ($(du -sh "$cache" | cut -f1))"
    fi
    ;;
  save)
    [ -d "$target/debug" ] || exit 0
    tmp="$cache.part.$$"
    rm -rf "$tmp"
    mkdir -p "$tmp"
    # The build outputs only: not the packaged FMUs, the tests' own files
    # or anything a test wrote under target/. Hard links where the cache is
    # on the clone's file system (cargo never rewrites a fresh artifact, and
    # a restore copies), a copy where it is not.
    for d in debug release fmu xtask-for-tests; do
      [ -d "$target/$d" ] || continue
      cp -al "$target/$d" "$tmp/" 2>/dev/null || { rm -rf "${tmp:?}/$d"; cp -a "$target/$d" "$tmp/"; }
    done
    # This workspace's packages out (cargo knows their artifacts by name).
    pkgs=$(cargo metadata --no-deps --format-version 1 |
      python3 -c 'import json, sys; print(" ".join("-p " + p["name"] for p in json.load(sys.stdin)["packages"]))')
    # shellcheck disable=SC2086
    cargo clean --quiet --target-dir "$tmp" $pkgs
    [ -d "$tmp/xtask-for-tests" ] && cargo clean --quiet --target-dir "$tmp/xtask-for-tests" $pkgs
    rm -rf "$tmp"/*/incremental "$tmp"/xtask-for-tests/*/incremental
    size_kb=$(du -sk "$tmp" | cut -f1)
    if [ "$size_kb" -gt $((max_gb * 1024 * 1024)) ]; then
      echo "target cache: $((size_kb / 1024 / 1024)) GB, over $max_gb GB: not kept" >&2
      rm -rf "$tmp" "$cache"
      exit 0
    fi
    rm -rf "$cache"
    mv "$tmp" "$cache"
    echo "target/'s third-party builds saved in $cache ($((size_kb / 1024)) MB)"
    ;;
  *)
    echo "usage: $0 restore|save CACHE_DIR" >&2
    exit 2
    ;;
esac
