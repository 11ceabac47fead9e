#!/usr/bin/env bash
# Runs every test suite: formatting, the grammar (generated parser up to date,
# corpus and highlight tests), and the Rust workspace (unit, snapshot, CLI,
# robustness and property tests). Installs what is missing first.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v cargo >/dev/null 2>&1; then
  echo "test.sh: cargo not found; install Rust (rustup) first" >&2
  exit 2
fi
rustup component list --installed 2>/dev/null | grep -q '^rustfmt' || rustup component add rustfmt 2>/dev/null || true

# Peer validators for the back ends' output (Debian packages).
if ! command -v glslangValidator >/dev/null 2>&1; then
  echo "== installing glslang-tools"
  if [ "$(id -u)" = 0 ]; then apt-get update -qq && apt-get install -y -qq glslang-tools >/dev/null; else sudo apt-get update -qq && sudo apt-get install -y -qq glslang-tools >/dev/null; fi
fi

echo "== rustfmt"
cargo fmt --all -- --check

echo "== clippy"
cargo clippy --workspace --all-targets --locked -q -- -D warnings

echo "== grammar (installs tree-sitter-cli 0.27.1 when missing)"
scripts/grammar-check.sh

echo "== cargo test"
cargo test --workspace --locked

echo "== all test suites passed"
