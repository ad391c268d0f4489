#!/usr/bin/env bash
# Every test of the project, from a fresh clone: installs what the tests need,
# then runs the Rust suite (unit, integration, property, doc tests) and the
# Python suite under tests/ (against independent peers) when it has tests.
set -euo pipefail
cd "$(dirname "$0")/.."

# Each step's header carries the minutes and seconds since the start.
log() { printf '\n== %s [%d:%02d]\n' "$*" $((SECONDS / 60)) $((SECONDS % 60)); }

if ! command -v cargo >/dev/null 2>&1; then
  echo "cargo is not on PATH: install a Rust toolchain (rustup) first" >&2
  exit 1
fi

# Debian packages some tests need, installed with apt: libclang-dev for the
# bindgen build of the `fmi` importer crate (crates/fmu_export/tests/import.rs),
# openssl for the certificates of the TLS + access-control test
# (tests/python/test_zenoh_secure.py, crates/zenoh_bridge/config/secure/make-certs.sh),
# python3-enki2 (the Enki simulator, for the system python) and python3-venv
# for tests/enki, iproute2 (`ip netns`, veth) for the fleet test across
# network namespaces (tests/python/test_zenoh_fleet_netns.py), curl for
# zenohd's sources from crates.io.
DEBS=(libclang-dev openssl python3-enki2 python3-venv iproute2 curl)
if [ ${#DEBS[@]} -gt 0 ]; then
  missing=()
  for p in "${DEBS[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
  if [ ${#missing[@]} -gt 0 ]; then
    log "apt-get install ${missing[*]}"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"
  fi
fi

# One full build, not edited afterwards: incremental caches would only take
# disk (about 2 GB for this workspace).
export CARGO_INCREMENTAL="${CARGO_INCREMENTAL:-0}"

# What is built once per machine and reused by every clone lives outside the
# clone: OPERANT_CACHE, by default ~/.cache/operant.
cachedir="${OPERANT_CACHE:-${XDG_CACHE_HOME:-${HOME:-/tmp}/.cache}/operant}"

# The third-party part of target/ (zenoh, tokio, mavlink... built, and
# type-checked for clippy) is kept per machine in $cachedir/target-RUSTC and
# copied into a fresh clone's empty target/, so a second clone compiles only
# this workspace; saved again once the Rust suite has passed.
# OPERANT_TARGET_CACHE=0 builds everything from scratch.
if [ "${OPERANT_TARGET_CACHE:-1}" = 1 ]; then
  bash tests/target_cache.sh restore "$cachedir"
fi

log "cargo fmt --check"
cargo fmt --all -- --check

log "cargo clippy --all-targets"
cargo clippy --workspace --all-targets --features operant-zenoh/bench-examples --quiet -- -D warnings

log "cargo xtask fmu (dist/*.fmu, loaded by the importer tests)"
cargo xtask fmu

# cargo-nextest runs every test binary's tests side by side (one process a
# test), so the long ones of different crates overlap; the doc tests, which
# it does not run, then run on their own. Without it, cargo test.
if cargo nextest --version >/dev/null 2>&1; then
  log "cargo nextest run --workspace"
  cargo nextest run --workspace --no-fail-fast --cargo-quiet
  log "cargo test --workspace --doc"
  cargo test --workspace --doc --quiet
else
  log "cargo test --workspace"
  cargo test --workspace --quiet
fi
if [ "${OPERANT_TARGET_CACHE:-1}" = 1 ]; then
  log "target cache"
  bash tests/target_cache.sh save "$cachedir"
fi

# Python tests against independent peers (fmpy, eclipse-zenoh, pymavlink,
# python-can, cantools): a venv under the repo with the pinned packages.
# zenohd itself from crates.io at the zenoh version operant pins, with its
# storage manager plugin, unoptimised (about 3 to 7 minutes on two cores),
# built once per machine into a cache outside the clone
# (OPERANT_CACHE, by default ~/.cache/operant, as zenohd-VERSION-dev) and
# reused by every clone: the storage tests then run on zenohd routers as
# well as on `store --storage-manager`. OPERANT_ZENOHD=PATH uses a zenohd of
# your own; OPERANT_BUILD_ZENOHD=0 skips those variants (they are reported
# as skipped).
if [ "${OPERANT_BUILD_ZENOHD:-1}" = 1 ] && [ -z "${OPERANT_ZENOHD:-}" ]; then
  zv=$(sed -n 's/^version=//p' crates/zenoh_bridge/config/build-zenohd.sh)
  cache="$cachedir/zenohd-$zv-dev"
  if [ -x "$cache/zenohd" ] && [ -f "$cache/libzenoh_plugin_storage_manager.so" ]; then
    log "zenohd $zv and its storage manager plugin, cached in $cache"
  else
    log "zenohd $zv and its storage manager plugin, built into $cache"
    # Built beside the cache and moved in whole, so an interrupted build
    # never leaves a half-written cache; its build tree (1.3 GB) goes after.
    tmp="$cache.part.$$"
    rm -rf "$tmp"
    CARGO_TARGET_DIR="$tmp/build" bash crates/zenoh_bridge/config/build-zenohd.sh "$tmp/bin" dev
    rm -rf "$tmp/build" "$cache"
    mkdir -p "$(dirname "$cache")"
    mv "$tmp/bin" "$cache"
    rm -rf "$tmp"
  fi
  export OPERANT_ZENOHD="$cache/zenohd"
fi

# A venv with the pins: made once per machine in $cachedir (venv-KEY, keyed
# by the python, the venv options, the pip arguments and
# tests/requirements.txt) and linked into the clone as $1; a directory of
# your own there is kept and brought up to the pins instead.
# OPERANT_VENV_CACHE=0 makes it in the clone.
venv() {
  local link=$1 python=$2 opts=$3
  shift 3
  if [ -d "$link" ] && [ ! -L "$link" ] || [ "${OPERANT_VENV_CACHE:-1}" != 1 ]; then
    [ -x "$link/bin/python" ] || "$python" -m venv $opts "$link"
    "$link/bin/python" -m pip install --quiet --disable-pip-version-check "$@"
    return
  fi
  local key dir
  key=$({ "$python" --version; echo "$opts" "$@"; cat tests/requirements.txt; } | sha256sum | cut -c1-16)
  dir="$cachedir/venv${link#.venv}-$key"
  if [ ! -f "$dir/.complete" ]; then
    rm -rf "$dir"
    mkdir -p "$cachedir"
    "$python" -m venv $opts "$dir"
    "$dir/bin/python" -m pip install --quiet --disable-pip-version-check "$@"
    touch "$dir/.complete"
  fi
  ln -sfn "$dir" "$link"
}

if ls tests/python/test_*.py >/dev/null 2>&1; then
  log "python venv (.venv) with tests/requirements.txt"
  venv .venv python3 "" -r tests/requirements.txt
  log "pytest tests/python"
  .venv/bin/python -m pytest -q --durations=25 tests/python
fi

# The Enki test bed: pyenki is built for Debian's python, so its venv is made
# from /usr/bin/python3 with the system site packages, and gets the same pins.
if ls tests/enki/test_*.py >/dev/null 2>&1; then
  log "python venv (.venv-enki, system python + python3-enki2)"
  venv .venv-enki /usr/bin/python3 --system-site-packages \
    -c tests/requirements.txt pytest fmpy numpy eclipse-zenoh
  log "pytest tests/enki"
  .venv-enki/bin/python -m pytest -q --durations=5 tests/enki
fi

log "all tests passed"
