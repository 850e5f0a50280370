#!/usr/bin/env bash
# cli-reference.sh AEVSIM SRC [--check]: docs/cli.md, every command's --help
# in one page, written from the binary so the two cannot drift. Without
# --check it prints the page; with it, it compares the page with
# SRC/docs/cli.md and fails (exit 1, with a diff) when they differ, which a
# ctest does. Paths under SRC (built-in defaults) are written <source>/...
set -eu
BIN=$1
SRC=$(cd "$2" && pwd)
CHECK=${3:-}

page() {
  cat <<'HEAD'
# Command reference

Every command's `--help`, as the program prints it. This page is written by
`scripts/cli-reference.sh build/aevsim . > docs/cli.md`, and a test
(`test_cli_reference`) fails when it no longer matches the program. Paths
inside the source tree are shown as `<source>/`. Exit statuses and every
error message are in [errors.md](errors.md).

HEAD
  local cmds
  cmds=$("$BIN" --help | awk '/^Commands:/{on=1; next} on && /^  [a-z]/{print $1} on && /^$/{exit}')
  printf '## aevsim\n\n```text\n'
  "$BIN" --help
  printf '```\n'
  for c in $cmds; do
    printf '\n## aevsim %s\n\n```text\n' "$c"
    "$BIN" "$c" --help
    printf '```\n'
  done
}

out=$(page | SRC=$SRC python3 -c 'import os, sys; sys.stdout.write(sys.stdin.read().replace(os.environ["SRC"] + "/", "<source>/"))')
# The help wraps its lines around the built-in default paths, whose length
# depends on where the tree is; the check therefore compares the words, not
# the line breaks.
words() { tr -s '[:space:]' ' '; }
if [ "$CHECK" = --check ]; then
  if [ "$(words <"$SRC/docs/cli.md")" != "$(printf '%s\n' "$out" | words)" ]; then
    diff -u "$SRC/docs/cli.md" <(printf '%s\n' "$out")
    echo "docs/cli.md is not what the program prints: run" \
      "scripts/cli-reference.sh BUILD/aevsim . > docs/cli.md" >&2
    exit 1
  fi
  echo "docs/cli.md matches every command's --help"
else
  printf '%s\n' "$out"
fi
