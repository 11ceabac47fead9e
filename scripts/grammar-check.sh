#!/usr/bin/env bash
# Checks the tree-sitter grammar in grammar/:
#   1. the committed generated parser (grammar/src/) matches what
#      `tree-sitter generate` makes from grammar/grammar.js today;
#   2. `tree-sitter test` passes: corpus tests (grammar/test/corpus), query
#      compilation (grammar/queries) and highlight tests (grammar/test/highlight).
#
# Usage: scripts/grammar-check.sh        (from any directory)
#
# Needs tree-sitter CLI 0.27.1 (the generated parser depends on the CLI
# version). It is looked up on PATH, then in $CARGO_HOME/bin (~/.cargo/bin),
# and installed with `cargo install --locked tree-sitter-cli@0.27.1` when
# neither has that version. Also needs a C compiler (`cc`): `tree-sitter test`
# compiles the parser. No node/npm, no TTY, no stdin, no tree-sitter
# config of the user's: config and compiled parser live in a temporary
# directory that is removed at exit. Prints one summary line on success and
# the tool's output on failure.
set -euo pipefail

readonly TS_VERSION="0.27.1"

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
grammar="$repo/grammar"

die() {
  printf 'grammar-check: %s\n' "$*" >&2
  exit 1
}

[[ -f "$grammar/grammar.js" ]] || die "no grammar at $grammar/grammar.js"

# --- tree-sitter CLI ----------------------------------------------------------

has_version() {
  # `tree-sitter --version` prints "tree-sitter 0.27.1" (maybe with a suffix).
  local out
  out="$("$1" --version 2>/dev/null </dev/null)" || return 1
  [[ "$out" == "tree-sitter $TS_VERSION" || "$out" == "tree-sitter $TS_VERSION "* ]]
}

cargo_bin="${CARGO_HOME:-${HOME:-}/.cargo}/bin"
ts=""
for candidate in "$(command -v tree-sitter 2>/dev/null || true)" "$cargo_bin/tree-sitter"; do
  if [[ -n "$candidate" && -x "$candidate" ]] && has_version "$candidate"; then
    ts="$candidate"
    break
  fi
done
if [[ -z "$ts" ]]; then
  command -v cargo >/dev/null 2>&1 || die "tree-sitter $TS_VERSION not found and cargo is not installed"
  printf 'grammar-check: installing tree-sitter-cli %s with cargo (a few minutes)\n' "$TS_VERSION" >&2
  if ! log="$(cargo install --locked "tree-sitter-cli@$TS_VERSION" 2>&1 </dev/null)"; then
    printf '%s\n' "$log" >&2
    die "cargo install --locked tree-sitter-cli@$TS_VERSION failed"
  fi
  ts="$cargo_bin/tree-sitter"
  has_version "$ts" || die "installed $ts but it does not report version $TS_VERSION"
fi

# --- isolated environment -------------------------------------------------------

tmp="$(mktemp -d "${TMPDIR:-/tmp}/grammar-check.XXXXXX")"
snapshot="$tmp/src"
restore_src=false

cleanup() {
  if $restore_src; then
    # Put the committed generated files back exactly as they were.
    rm -rf "$grammar/src"
    cp -a "$snapshot" "$grammar/src"
  fi
  rm -rf "$tmp"
}
trap cleanup EXIT

# A config directory of our own (TREE_SITTER_DIR wins over the user's
# ~/.config/tree-sitter), and a private directory for the compiled parser, so
# that nothing is read from or written to $HOME and no `init-config` is needed.
mkdir -p "$tmp/config" "$tmp/lib" "$tmp/xdg-cache"
printf '{\n  "parser-directories": []\n}\n' >"$tmp/config/config.json"
export TREE_SITTER_DIR="$tmp/config"
export TREE_SITTER_LIBDIR="$tmp/lib"
export XDG_CACHE_HOME="$tmp/xdg-cache"
export TREE_SITTER_JS_RUNTIME=native
if [[ ! -t 1 && -z "${NO_COLOR:-}" ]]; then
  export NO_COLOR=1
fi

cd "$grammar"

# --- 1. the generated parser is up to date ----------------------------------------

[[ -d src ]] || die "grammar/src/ is missing: run 'cd grammar && TREE_SITTER_JS_RUNTIME=native tree-sitter generate'"
cp -a src "$snapshot"
restore_src=true

if ! log="$("$ts" generate 2>&1 </dev/null)"; then
  printf '%s\n' "$log" >&2
  die "tree-sitter generate failed (grammar/grammar.js has an error)"
fi

stale=()
for f in parser.c grammar.json node-types.json tree_sitter/parser.h tree_sitter/alloc.h tree_sitter/array.h; do
  if [[ ! -f "$snapshot/$f" ]] || ! cmp -s "$snapshot/$f" "src/$f"; then
    stale+=("grammar/src/$f")
  fi
done
if ((${#stale[@]} > 0)); then
  {
    printf 'grammar-check: the committed generated parser is stale; these files differ from what\n'
    printf 'tree-sitter %s generates from grammar/grammar.js:\n' "$TS_VERSION"
    printf '  %s\n' "${stale[@]}"
    if ! cmp -s "$snapshot/grammar.json" src/grammar.json 2>/dev/null; then
      printf '\nFirst lines of the grammar.json difference (committed -> generated):\n'
      diff -u "$snapshot/grammar.json" src/grammar.json | head -n 40 || true
    fi
    printf '\nRegenerate and commit grammar/src/:\n'
    printf '  cd grammar && TREE_SITTER_JS_RUNTIME=native tree-sitter generate\n'
  } >&2
  exit 1
fi
# Identical: nothing to put back.
restore_src=false

# --- 2. tree-sitter test ------------------------------------------------------------

if ! log="$("$ts" test 2>&1 </dev/null)"; then
  printf '%s\n' "$log" >&2
  die "tree-sitter test failed"
fi

# Summary. Corpus and highlight results are listed one per line with a check
# mark; highlight lines end in "(N assertions)".
passed_lines="$(grep -F '✓' <<<"$log" || true)"
highlight_files="$(grep -c 'assertions)' <<<"$passed_lines" || true)"
assertions="$(grep -o '([0-9]* assertions)' <<<"$passed_lines" | tr -dc '0-9\n' | awk '{s += $1} END {print s + 0}')"
corpus_tests="$(($(grep -c . <<<"$passed_lines" || true) - highlight_files))"
printf 'grammar-check: ok (tree-sitter %s; generated parser up to date; %d corpus tests, %d highlight files with %d assertions)\n' \
  "$TS_VERSION" "$corpus_tests" "$highlight_files" "$assertions"
