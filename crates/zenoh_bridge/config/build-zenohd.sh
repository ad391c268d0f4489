#!/usr/bin/env bash
# Builds zenohd and its storage manager plugin from crates.io at the zenoh
# version operant pins (1.10.2), in one cargo workspace: zenohd refuses a
# plugin built with other zenoh features ("Plugin compatibility mismatch"),
# and a plugin built on its own lacks zenohd's `runtime_plugins`.
#
#   build-zenohd.sh DIR        (5 to 12 minutes on two cores)
#
# Writes DIR/zenohd and DIR/libzenoh_plugin_storage_manager.so side by side
# (zenohd looks for plugins beside itself). Then, for example:
#
#   DIR/zenohd -c router.json5                       # secure/router.json5
#   OPERANT_ZENOHD=DIR/zenohd pytest tests/python/test_zenoh_fleet_storage.py
set -euo pipefail
out=${1:?usage: build-zenohd.sh DIR}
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
cargo build --release -p zenohd -p zenoh-plugin-storage-manager --target-dir "$target"
cp "$target/release/zenohd" "$target/release/libzenoh_plugin_storage_manager.so" "$out/"
echo "zenohd $version and its storage manager plugin in $out"
