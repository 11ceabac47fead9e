#!/usr/bin/env bash
# Runs every test suite: formatting, the grammar (generated parser up to date,
# corpus and highlight tests), the Rust workspace (unit, snapshot, CLI,
# robustness and property tests) and the VS Code extension (unit, grammar,
# protocol and package tests). Installs what is missing first.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v cargo >/dev/null 2>&1; then
  echo "test.sh: cargo not found; install Rust (rustup) first" >&2
  exit 2
fi
for c in rustfmt clippy; do
  rustup component list --installed 2>/dev/null | grep -q "^$c" || rustup component add "$c" 2>/dev/null || true
done

# Peer tools for the back ends' output and the cost model (Debian packages):
# glslangValidator and spirv-opt for GLSL, Mesa for ARB programs.
missing=""
command -v glslangValidator >/dev/null 2>&1 || missing="$missing glslang-tools"
command -v spirv-opt >/dev/null 2>&1 || missing="$missing spirv-tools"
# Mesa (EGL + llvmpipe) loads the ARB programs the ARB back end emits.
ldconfig -p 2>/dev/null | grep -q 'libEGL.so.1 ' || missing="$missing libegl1"
ls /usr/lib/*/libEGL_mesa.so.0 >/dev/null 2>&1 || missing="$missing libegl-mesa0"
ls /usr/lib/*/dri/swrast_dri.so >/dev/null 2>&1 || missing="$missing libgl1-mesa-dri"
# Vulkan on the CPU (Mesa's lavapipe) runs the compiled WGSL through wgpu:
# the GPU oracle of tests/differential.rs. No adapter there is a failure.
ldconfig -p 2>/dev/null | grep -q 'libvulkan.so.1 ' || missing="$missing libvulkan1"
ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1 || missing="$missing mesa-vulkan-drivers"
# Neovim (0.7 or later) is the real LSP client of cli/tests/nvim.rs.
command -v nvim >/dev/null 2>&1 || missing="$missing neovim"
# The preview window runs under Xvfb in cli/tests/preview.rs: the X server,
# the libraries winit opens at run time, and the font the window draws with.
command -v xvfb-run >/dev/null 2>&1 || missing="$missing xvfb xauth"
for lib in libX11-xcb.so.1 libXcursor.so.1 libXi.so.6 libXrandr.so.2 libxkbcommon-x11.so.0; do
  ldconfig -p 2>/dev/null | grep -q "$lib " || missing="$missing $(
    case $lib in
      libX11-xcb*) echo libx11-xcb1 ;; libXcursor*) echo libxcursor1 ;; libXi.*) echo libxi6 ;;
      libXrandr*) echo libxrandr2 ;; *) echo libxkbcommon-x11-0 ;;
    esac)"
done
[ -f /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf ] || missing="$missing fonts-dejavu-core"
# The VSIX carries the server binary with its debug information stripped;
# the extension's preview page is tested in headless Chromium.
command -v strip >/dev/null 2>&1 || missing="$missing binutils"
command -v chromium >/dev/null 2>&1 || missing="$missing chromium"
if [ -n "$missing" ]; then
  echo "== installing$missing"
  sudo_=""; [ "$(id -u)" = 0 ] || sudo_="sudo"
  $sudo_ apt-get update -qq && $sudo_ apt-get install -y -qq $missing >/dev/null
fi

echo "== rustfmt"
cargo fmt --all -- --check

echo "== clippy"
cargo clippy --workspace --all-targets --locked -q -- -D warnings

echo "== grammar (installs tree-sitter-cli 0.27.1 when missing)"
scripts/grammar-check.sh

echo "== cargo test"
# Mesa wants a private runtime directory (it only warns without one).
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
cargo test --workspace --locked

echo "== VS Code extension (npm packages from the registry, as package-lock.json pins them)"
if ! command -v npm >/dev/null 2>&1; then
  echo "test.sh: npm not found; install Node.js 20 or later first" >&2
  exit 2
fi
target="$(cd "${CARGO_TARGET_DIR:-target}" && pwd)"
(
  cd vscode-extension
  npm ci --no-audit --no-fund --loglevel=error
  npm run build
  RTSL_BIN="$target/debug/rtsl" npm test
)

echo "== all test suites passed"
