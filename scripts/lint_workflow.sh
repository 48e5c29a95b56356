#!/usr/bin/env bash
# `snakemake --lint`, failing on every lint except one we decline on purpose: "Specify a conda environment
# or container for each rule". emgsim's software environment is the hash-pinned environment.lock installed
# into .venv by `make`, the same for every rule; a conda env per rule would be a second, untested way to
# build it. Every other lint fails the check.
set -euo pipefail
snakemake=${1:-.venv/bin/snakemake}
out=$(mktemp)
trap 'rm -f "$out"' EXIT
"$snakemake" --lint text >"$out" 2>&1 || true
others=$(grep -E '^    \* ' "$out" | grep -v 'Specify a conda environment or container for each rule' || true)
if [ -n "$others" ]; then
  cat "$out"
  echo "snakemake --lint: lints other than the conda-environment one:" >&2
  echo "$others" >&2
  exit 1
fi
echo "snakemake --lint: clean (apart from the declined per-rule conda environment lint)"
