#!/usr/bin/env bash
# Renders the chapter's figures (examples/scenes/*.toml) into docs/gallery/
# for the README, with the GPU backend (lavapipe without a GPU).
set -euo pipefail
cd "$(dirname "$0")/.."
size="${1:-256x256}"
cargo build --release -q -p rtsl
bin="${CARGO_TARGET_DIR:-target}/release/rtsl"
mkdir -p docs/gallery
for scene in examples/scenes/*.toml; do
    name="$(basename "$scene" .toml)"
    "$bin" render "$scene" -o "docs/gallery/$name.png" --size "$size"
    echo "docs/gallery/$name.png"
done
