#!/usr/bin/env bash
# Builds zenohd and its storage manager plugin from crates.io at the zenoh
# version operant pins (1.10.2), in one cargo workspace: zenohd refuses a
# plugin built with other zenoh features ("Plugin compatibility mismatch"),
# and a plugin built on its own lacks zenohd's `runtime_plugins`.
#
#   build-zenohd.sh DIR [release|dev]
#
# release (the default, for a deployment) takes 5 to 12 minutes on two
# cores; dev (unoptimised, no debug info: what the test command builds for
# its storage tests) about 3.
#
# Writes DIR/zenohd and DIR/libzenoh_plugin_storage_manager.so side by side
# (zenohd looks for plugins beside itself). Then, for example:
#
#   DIR/zenohd -c router.json5                       # secure/router.json5
#   OPERANT_ZENOHD=DIR/zenohd pytest tests/python/test_zenoh_fleet_storage.py
set -euo pipefail
out=${1:?usage: build-zenohd.sh DIR [release|dev]}
profile=${2:-release}
case "$profile" in
  release) dir=release ;;
  dev) dir=debug; export CARGO_PROFILE_DEV_DEBUG=false ;;
  *) echo "build-zenohd.sh: profile must be release or dev, not $profile" >&2; exit 2 ;;
esac
version=1.10.2
mkdir -p "$out"
out=$(cd "$out" && pwd)
ws=$(mktemp -d)
trap 'rm -rf "$ws"' EXIT
cd "$ws"
for crate in zenohd zenoh-plugin-storage-manager; do
  curl -fsSL "https://static.crates.io/crates/$crate/$crate-$version.crate" | tar xz
  mv "$crate-$version" "$crate"
done
# zenohd's own lock file, so its dependencies are the ones it was released with.
cp zenohd/Cargo.lock .
printf '[workspace]\nmembers = ["zenohd", "zenoh-plugin-storage-manager"]\nresolver = "2"\n' > Cargo.toml
target=${CARGO_TARGET_DIR:-$ws/target}
cargo build --profile "$profile" -p zenohd -p zenoh-plugin-storage-manager --target-dir "$target"
cp "$target/$dir/zenohd" "$target/$dir/libzenoh_plugin_storage_manager.so" "$out/"
echo "zenohd $version ($profile) and its storage manager plugin in $out"
