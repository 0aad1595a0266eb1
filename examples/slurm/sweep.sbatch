#!/bin/bash
# A granrheo sweep as a Slurm job array: array task I runs point I of the sweep
# (`granrheo sweep SWEEP --out DIR --point I`), each an ordinary run directory DIR/points/NAME.
# Submit one task per point, then the tables once every task has ended:
#
#   N=$(granrheo sweep SWEEP.toml --out DIR --list | tail -n +2 | wc -l)
#   JOBID=$(sbatch --parsable --array=0-$((N-1)) examples/slurm/sweep.sbatch SWEEP.toml DIR)
#   sbatch --dependency=afterany:$JOBID --wrap "granrheo collect DIR"
#
# afterany, not afterok: collect should write sweep.csv whatever happened, since that is where
# a failed point's reason shows. Submitting the same array again runs only what is not done
# (a done point exits 0 at once; a stopped one resumes from its checkpoint).
#
# Arguments: $1 the sweep file, $2 the sweep directory; without them, SWEEP and OUT from the
# environment (sbatch passes the submitting shell's environment on by default). GRANRHEO names
# the binary (default: granrheo on PATH). Paths are relative to the directory sbatch was run
# in, where the job starts.
#
# The #SBATCH lines are defaults; options given to sbatch override them (e.g. `sbatch -c 4
# --time=12:00:00 -p PARTITION ...`). Points are independent single-node runs: --cpus-per-task
# becomes the point's OpenMP threads (one is best below about 3000 grains; docs/performance.md).
# Slurm sends SIGTERM at the time limit; granrheo then writes a checkpoint and exits 143, so a
# resubmission continues where the task stopped.
#
#SBATCH --job-name=granrheo-sweep
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output=granrheo-sweep-%A_%a.out

set -euo pipefail

SWEEP=${1:-${SWEEP:-}}
OUT=${2:-${OUT:-}}
GRANRHEO=${GRANRHEO:-granrheo}

if [[ -z $SWEEP || -z $OUT ]]; then
  echo "usage: sbatch --array=0-N-1 $0 SWEEP.toml DIR (or SWEEP and OUT in the environment)" >&2
  exit 2
fi
if [[ -z ${SLURM_ARRAY_TASK_ID:-} ]]; then
  echo "$0: not an array task (submit with sbatch --array=0-N-1)" >&2
  exit 2
fi

# exec: the signals Slurm sends at the time limit or on scancel reach granrheo itself, and the
# task's exit code is granrheo's (0 done, 1 failed, 2 bad input, 130/143 stopped).
exec "$GRANRHEO" sweep "$SWEEP" --out "$OUT" --point "$SLURM_ARRAY_TASK_ID" \
  --threads "${SLURM_CPUS_PER_TASK:-1}"
