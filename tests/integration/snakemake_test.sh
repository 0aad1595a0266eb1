#!/bin/bash
# examples/snakemake/Snakefile runs the small sweep with Snakemake (two jobs at a time) to the
# same tables as `granrheo sweep --jobs 2`: sweep.csv equal but for the timing columns,
# summary.csv byte for byte.
# Usage: snakemake_test.sh GRANRHEO SOURCE_DIR SCRATCH_DIR
set -euo pipefail

granrheo=$(realpath "$1")
src=$(realpath "$2")
scratch=$3
source "$src/tests/integration/common.sh"

if ! command -v snakemake >/dev/null; then
  echo "skipped: snakemake is not installed"
  exit 77
fi
if ! command -v python3 >/dev/null; then
  echo "skipped: python3 is not installed (the table comparison needs it)"
  exit 77
fi

rm -rf "$scratch"
mkdir -p "$scratch"
scratch=$(realpath "$scratch")
small_sweep "$scratch/small.toml"

"$granrheo" sweep "$scratch/small.toml" --out "$scratch/pool" --jobs 2 --quiet

# Snakemake writes .snakemake/ under --directory and caches under HOME and XDG_CACHE_HOME:
# all of it inside the scratch dir, so the test leaves nothing behind and needs no writable
# home. Absolute paths, since the Snakefile resolves relative ones against --directory.
mkdir -p "$scratch/smk/home" "$scratch/smk/cache"
rc=0
HOME=$scratch/smk/home XDG_CACHE_HOME=$scratch/smk/cache \
  snakemake -s "$src/examples/snakemake/Snakefile" --directory "$scratch/smk" --cores 2 \
  --config sweep="$scratch/small.toml" out="$scratch/snakemake" granrheo="$granrheo" \
  >"$scratch/snakemake.log" 2>&1 || rc=$?
if [[ $rc -ne 0 ]]; then
  tail -n 30 "$scratch/snakemake.log" >&2
  echo "snakemake exited $rc" >&2
  exit 1
fi

same_tables "$scratch/pool" "$scratch/snakemake"

# A second invocation finds everything up to date and runs nothing.
HOME=$scratch/smk/home XDG_CACHE_HOME=$scratch/smk/cache \
  snakemake -s "$src/examples/snakemake/Snakefile" --directory "$scratch/smk" --cores 2 \
  --config sweep="$scratch/small.toml" out="$scratch/snakemake" granrheo="$granrheo" \
  >"$scratch/snakemake-again.log" 2>&1
if ! grep -q "Nothing to be done" "$scratch/snakemake-again.log"; then
  tail -n 30 "$scratch/snakemake-again.log" >&2
  echo "a second snakemake invocation ran jobs again" >&2
  exit 1
fi
echo "snakemake: 4 points, tables identical to the local pool's"
