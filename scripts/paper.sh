#!/usr/bin/env bash
# Reproduces the figures of Otsuki & Hayakawa (oscillatory shear of jammed frictionless grains):
#   Fig. 1  DEM, gamma0 = 1e-4, omega = 1e-1, 1e-2, 1e-3          studies/paper/fig1-{3d,2d}.toml
#   Fig. 2  DEM, gamma0 = 1,    omega = 1e-1, 1e-2, 1e-3, 1e-4    studies/paper/fig2-{3d,2d}.toml
#   Fig. 3  the paper's model (G = 0.02, eta' = 0.06, gamma_c = 0.06) under the Fig. 2 protocol
# at N = 4000 for 3D spheres at phi = 0.67 (the default) and 2D disks at phi = 0.87, each DEM
# figure a sweep over an ensemble of 8 packings (the paper's curves are ensemble averages), then
# the Kelvin-Voigt fits at gamma0 = 1e-4, the paper's model fitted to the DEM runs of Fig. 2, and
# the figures (PNG and PDF) in $PAPER_DIR/figures (with the default settings also copied to
# docs/figures, where docs/paper-reproduction.md shows them): the mean over the packings with a
# band of one standard error, and tables.md (and .json) of the moduli, plateau stresses and fits
# as mean and standard error over the packings. Also a snapshot of a sheared 2D packing and its
# contact-force network.
#
# Each sweep runs into $PAPER_DIR/<name> (e.g. runs/paper/fig2-3d) from a copy of its sweep file
# written beside it, $PAPER_DIR/<name>.toml, with the settings below put in; running the script
# again resumes every sweep where it stopped (a done point is not run again) and redoes the fits
# and figures. A sweep directory refuses a changed sweep file, so one directory holds one
# setting: without PAPER_DIR the directory is runs/paper, or, when a setting is not the default,
# runs/paper-<the settings> (PAPER_SAMPLES=2 PAPER_N=250: runs/paper-samples2-n250); a PAPER_DIR
# given must differ for each setting.
#
# The fits are one per packing (`granrheo fit --offset` over that packing's frequencies, the
# points of one seed sharing one prepared packing, with the packing's own residual stress S0
# free) and tables.md gives each parameter's mean and standard error over the packings: a joint
# fit of every packing with one S0 would leave the packing-to-packing scatter of S0, larger than
# the whole response at gamma0 = 1e-4, in its residuals, and its errors would not see that
# scatter.
#
# Environment: PAPER_DIR (above), PAPER_SAMPLES (8, the packings of each sweep), PAPER_N (4000),
# PAPER_MEASURED_CYCLES (3, after 1 transient cycle), PAPER_JOBS (points at once, one thread
# each; default: the number of cores), GRANRHEO_BIN (build/release/src/cli/granrheo), PACKINGS
# (runs/packings: the prepared packings, shared with the other studies: granrheo sweep --packings),
# PAPER_DIMENSIONS ("3 2": the systems whose sweeps and fits run; "3" or "2" alone leaves the
# other half's sweeps as they are in the same directory, so a later run with both adds them; the
# figures show every sweep the directory holds).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${GRANRHEO_BIN:-build/release/src/cli/granrheo}
samples=${PAPER_SAMPLES:-8}
n=${PAPER_N:-4000}
measured=${PAPER_MEASURED_CYCLES:-3}
dimensions=${PAPER_DIMENSIONS:-3 2}
[[ $dimensions =~ ^(3|2|3\ 2|2\ 3)$ ]] \
  || { echo "paper.sh: PAPER_DIMENSIONS=$dimensions: expected \"3 2\", \"3\" or \"2\"" >&2; exit 2; }
for setting in "PAPER_SAMPLES=$samples" "PAPER_N=$n" "PAPER_MEASURED_CYCLES=$measured"; do
  [[ ${setting#*=} =~ ^[1-9][0-9]*$ ]] \
    || { echo "paper.sh: $setting: expected a whole number >= 1" >&2; exit 2; }
done
cycles=$((measured + 1))
tag=""
[ "$samples" != 8 ] && tag+="-samples$samples"
[ "$n" != 4000 ] && tag+="-n$n"
[ "$measured" != 3 ] && tag+="-measured$measured"
out=${PAPER_DIR:-runs/paper$tag}
jobs=()
[ -n "${PAPER_JOBS:-}" ] && jobs=(--jobs "$PAPER_JOBS")
py=/usr/bin/python3
mkdir -p "$out"
start=$(date +%s)

# The copy of studies/paper/NAME.toml with the settings in: each line replaced must be there,
# else the copy would silently keep the file's value.
write_sweep() {
  local name=$1 copy="$out/$1.toml"
  local lines=("samples = $samples" "\"system.n\" = $n" "\"shear.cycles\" = $cycles.0")
  { echo "# scripts/paper.sh's copy of studies/paper/$name.toml, with PAPER_SAMPLES=$samples" \
         "PAPER_N=$n PAPER_MEASURED_CYCLES=$measured."
    sed -e "s/^samples = .*/${lines[0]}/" -e "s/^\"system\.n\" = .*/${lines[1]}/" \
        -e "s/^\"shear\.cycles\" = .*/${lines[2]}/" "studies/paper/$name.toml"
  } > "$copy.tmp"
  for line in "${lines[@]}"; do
    grep -qxF "$line" "$copy.tmp" \
      || { echo "paper.sh: studies/paper/$name.toml: no line to set $line" >&2; exit 2; }
  done
  # Refused before the copy is replaced: granrheo sweep would refuse the directory too, but
  # only after the copy that records the directory's settings had been overwritten.
  if [ -d "$out/$name" ] && [ -f "$copy" ] \
      && ! cmp -s <(grep -v '^#' "$copy") <(grep -v '^#' "$copy.tmp"); then
    echo "paper.sh: $out/$name is a sweep of other settings" \
         "($(head -1 "$copy" | sed 's/.*with //; s/\.$//')) or of an older" \
         "studies/paper/$name.toml; set PAPER_DIR to another directory" >&2
    rm -f "$copy.tmp"
    exit 2
  fi
  mv "$copy.tmp" "$copy"
}

# Fig. 2 first: its omega = 1e-4 points are the longest, and each sweep runs longest first.
sweeps=()
for name in fig2-3d fig2-2d fig1-3d fig1-2d; do
  [[ " $dimensions " == *" ${name: -2:1} "* ]] && sweeps+=("$name")
done
echo "granrheo paper: ${#sweeps[@]} sweeps of $samples packings at N = $n," \
     "$measured measured cycles, into $out (logs in $out/<sweep>/logs)"
for name in "${sweeps[@]}"; do
  write_sweep "$name"
  echo "granrheo paper: sweep $name"
  "$bin" sweep "$out/$name.toml" --out "$out/$name" --packings "${PACKINGS:-runs/packings}" \
    "${jobs[@]}" \
    || { echo "paper.sh: sweep $name failed ($out/$name/logs/*.failed)" >&2; exit 1; }
done

for omega in 1e-1 1e-2 1e-3 1e-4; do
  "$bin" model --quiet --model otsuki-hayakawa --out "$out/fig3/omega$omega" \
    --set shear.gamma0=1 --set shear.omega="$omega" --set shear.cycles="$cycles" \
    --set shear.transient_cycles=1
done

# One fit per packing (the header says why), into $out/fit-NAME/seedK.json (and .txt).
fit_each() {
  local model=$1 sweep=$2 name=$3
  shift 3
  rm -rf "${out:?}/fit-$name"
  mkdir -p "$out/fit-$name"
  local seed dirs
  for seed in $("$py" scripts/sweep_table.py "$sweep" --seeds); do
    mapfile -t dirs < <("$py" scripts/sweep_table.py "$sweep" --seed "$seed" "$@")
    local result="$out/fit-$name/seed$seed"
    "$bin" fit "${dirs[@]}" --offset --model "$model" --out "$result.json" > "$result.txt" 2>&1 \
      || { cat "$result.txt" >&2; exit 1; }
  done
}
for dim in $dimensions; do
  fit_each kelvin-voigt "$out/fig1-${dim}d" "kelvin-voigt-${dim}d"
  fit_each otsuki-hayakawa "$out/fig2-${dim}d" "otsuki-hayakawa-${dim}d"
  fit_each otsuki-hayakawa "$out/fig2-${dim}d" "otsuki-hayakawa-low-omega-${dim}d" \
    --max shear.omega=1e-3
done

"$py" scripts/paper_figures.py "$out"
mkdir -p "$out/figures"
# The grains: a 2D packing at gamma = 1 on the first rise, with its contact-force network.
if [[ " $dimensions " == *" 2 "* ]]; then
  "$bin" run --quiet --overwrite --out "$out/snapshot-2d" --set system.dimension=2 \
    --set system.phi=0.87 --set system.n="$n" --set shear.cycles=0.25 \
    --set shear.transient_cycles=0 --set output.trajectory_every=785
  "$py" scripts/snapshot.py "$out/snapshot-2d/trajectory.xyz" --out "$out/figures/snapshot-2d.png"
fi
# The docs' figures are those of the full study: only the default settings, both dimensions,
# into the default directory, replace them.
if [ -z "$tag" ] && [ -z "${PAPER_DIR:-}" ] && [[ " $dimensions " == *" 3 "* ]] \
   && [[ " $dimensions " == *" 2 "* ]]; then
  mkdir -p docs/figures
  for figure in fig1-3d fig1-2d fig2-3d fig2-3d-slow fig2-2d fig2-2d-slow fig3 fig3-slow \
                snapshot-2d; do
    cp "$out/figures/$figure.png" "docs/figures/$figure.png"
  done
  echo "granrheo paper: copied the figures into docs/figures"
fi
echo "granrheo paper: finished in $(( $(date +%s) - start )) s; figures in $out/figures"
