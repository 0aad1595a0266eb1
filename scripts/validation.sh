#!/usr/bin/env bash
# The validation study (docs/validation.md): the sweeps studies/validation/timestep-3d.toml,
# size-3d.toml, size-64000-3d.toml and cycles-3d.toml, each resumed where an earlier run left
# it, then scripts/validation.py on the four (tables in $VALIDATION_DIR/validation.md and
# .json, and, when all four are complete, in the <!-- validation:NAME --> blocks of
# docs/validation.md) and the figures docs/figures/validation-{timestep,size,cycles}.png. Prints
# the wall time.
#
# A sweep with failed points does not stop the others or the analysis, which leaves out the
# points not done; the script then exits with that sweep's code. An interrupted sweep (Ctrl-C,
# SIGTERM) stops the script at once: the same command continues it.
#
# Environment: VALIDATION_DIR (runs/validation), GRANRHEO_BIN (build/release/src/cli/granrheo),
# JOBS (points at once; default: the cores), VALIDATION_STUDIES (studies/validation: the
# directory of the four sweep files, for smaller copies of them), PACKINGS (runs/packings: the
# prepared packings, shared with the other studies: granrheo sweep --packings).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${GRANRHEO_BIN:-build/release/src/cli/granrheo}
out=${VALIDATION_DIR:-runs/validation}
studies=${VALIDATION_STUDIES:-studies/validation}
start=$(date +%s)
jobs=()
[ -n "${JOBS:-}" ] && jobs=(--jobs "$JOBS")
status=0
dirs=()
for study in timestep-3d size-3d size-64000-3d cycles-3d; do
  rc=0
  "$bin" sweep "$studies/$study.toml" --out "$out/$study" --packings "${PACKINGS:-runs/packings}" \
    "${jobs[@]}" || rc=$?
  case $rc in
    0) ;;
    130 | 143) exit "$rc" ;;
    *) status=$rc ;;
  esac
  [ -f "$out/$study/sweep.csv" ] && dirs+=("$out/$study")
done
# The docs' tables are those of the complete study: only the sweep files of studies/validation,
# every sweep ended with all of its points done, write them into docs/validation.md.
fill=()
if [ "$studies" = studies/validation ] && [ "$status" -eq 0 ] && [ "${#dirs[@]}" -eq 4 ]; then
  fill=(--fill docs/validation.md)
fi
/usr/bin/python3 scripts/validation.py --out "$out" "${fill[@]}" "${dirs[@]}"
mkdir -p docs/figures
for figure in timestep size cycles; do
  if [ -f "$out/validation-$figure.png" ]; then
    cp "$out/validation-$figure.png" "docs/figures/validation-$figure.png"
  fi
done
echo "make validation: $(($(date +%s) - start)) s"
exit "$status"
