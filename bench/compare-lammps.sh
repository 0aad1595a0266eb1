#!/usr/bin/env bash
# granrheo against LAMMPS on the same packing, one core each.
#
#   bench/compare-lammps.sh            # REPEATS=3 STEPS=5000 N=4000, the three systems below
#   REPEATS=1 STEPS=2000 SYSTEMS="3:0.67" bench/compare-lammps.sh
#
# For each system (SYSTEMS: dimension:phi pairs; default 3D phi = 0.67, 2D phi = 0.87 and
# 2D phi = 0.67, N grains of diameters 0.7, 0.8, 0.9, 1.0):
#   1. `granrheo export-lammps` prepares the packing `granrheo run` prepares for that config
#      (FIRE, seed 1; deterministic) and writes it as a LAMMPS data file;
#   2. REPEATS times, in alternation: `granrheo run` shears it for STEPS steps (gamma0 = 1,
#      omega = 1e-2, k = eta = 1, dt = 0.2, skin 0.3, an output row every OUTPUT_EVERY steps),
#      then LAMMPS shears the data file alike: pair gran/hooke (kn = 1, kt = 0, gamma_n = 2, so
#      that the dashpot gamma_n m_eff v_n with m_eff = 1/2 is eta v_n; no friction), fix deform
#      xy variable with remap v and flip yes (xy = gamma(t) L_y), fix nve/sphere, timestep 0.2,
#      neighbor 0.3 bin, neigh_modify delay 0 every 1 check yes, the contact pressure tensor
#      every OUTPUT_EVERY steps (thermo), one MPI rank;
#   3. prints the steps/s of every run (granrheo: summary.json's wall_time_s, the stepping only;
#      LAMMPS: "Loop time of"), the neighbor builds of each code, the median ratio
#      granrheo / LAMMPS, the shear stress of each as an order-of-magnitude check (granrheo's
#      S = -sigma_xy against LAMMPS's -pxy of the contact virial), and one JSON line per system
#      (prefixed "json: ") at the end.
# The first granrheo run also writes its step-0 frame; its positions are compared with the data
# file, which shows that both codes start from the same grains.
#
# granrheo's default integrator evaluates the forces twice per step (the velocity correction,
# src/integrate/sllod_leapfrog.hpp), LAMMPS's once; CORRECTIONS=0 runs granrheo with one
# evaluation per step too, for a comparison of the same work per step (the predictor alone:
# at dt = 0.2 it heats and unjams the dense packings, docs/physics.md, so not the physics of
# the default).
#
# FRICTION=1 compares the frictional laws instead: granrheo's contact.law = "linear-friction"
# with its defaults (kt = 2/7, eta_t = 1/2, mu = 0.5; two velocity corrections) against
# LAMMPS's pair gran/hooke/history 1 2/7 2 1 0.5 1 (gamma_t m_eff = eta_t with m_eff = 1/2;
# dampflag 1) and fix nve/sphere (with `disc` in 2D: granrheo's disks have I = m R^2 / 2).
#
# DT (default 0.2) sets both codes' time step, for a time-step series: keep STEPS * DT fixed to
# compare the same strain history.
#
# Environment: BUILD_DIR (default build/release), OUT (default runs/compare-lammps, or
# runs/compare-lammps-friction), REPEATS, STEPS, N, OUTPUT_EVERY (default 3, granrheo's
# auto_output_every), SYSTEMS, CORRECTIONS (granrheo's integrator.velocity_corrections;
# default: unset, the law's default: 1, or 2 with friction), FRICTION.
# Installs Debian's lammps package (binary lmp) when lmp is missing.
set -euo pipefail

cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build/release}
FRICTION=${FRICTION:-}
if [[ -n $FRICTION ]]; then OUT=${OUT:-runs/compare-lammps-friction}; else OUT=${OUT:-runs/compare-lammps}; fi
REPEATS=${REPEATS:-3}
STEPS=${STEPS:-5000}
N=${N:-4000}
OUTPUT_EVERY=${OUTPUT_EVERY:-3}
SYSTEMS=${SYSTEMS:-"3:0.67 2:0.87 2:0.67"}
CORRECTIONS=${CORRECTIONS:-}
DT=${DT:-0.2}
GRANRHEO=$BUILD_DIR/src/cli/granrheo
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive

if [[ ! -x $GRANRHEO ]]; then
  echo "compare-lammps: $GRANRHEO not found: build first (make build, or set BUILD_DIR)" >&2
  exit 2
fi
if ! command -v lmp >/dev/null; then
  echo "compare-lammps: installing Debian's lammps package" >&2
  if [[ $(id -u) -eq 0 ]]; then SUDO=(); else SUDO=(sudo); fi
  "${SUDO[@]}" apt-get install -y lammps >&2 || {
    "${SUDO[@]}" apt-get update >&2
    "${SUDO[@]}" apt-get install -y lammps >&2
  }
fi
for tool in jq awk; do
  command -v $tool >/dev/null || { echo "compare-lammps: $tool is needed" >&2; exit 2; }
done
LAMMPS_VERSION=$( (lmp -h || true) | awk '/Large-scale Atomic/ && !v { sub(/.*Simulator - /, ""); v = $0 } END { print v }')

# shear.cycles for exactly STEPS steps: total_steps rounds up, half a step short gives STEPS.
PERIOD_STEPS=$(awk -v dt="$DT" 'BEGIN { printf "%.17g", 2 * atan2(0, -1) / 0.01 / dt }')
CYCLES=$(awk -v s="$STEPS" -v p="$PERIOD_STEPS" 'BEGIN { printf "%.17g", (s - 0.5) / p }')

median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
json_array() { jq -s -c . ; }

write_lammps_input() {  # $1 = file, $2 = dimension
  cat >"$1" <<EOF
# Written by bench/compare-lammps.sh: the paper's system under the reference protocol
# (docs/performance.md: gamma0 = 1, omega = 1e-2, one core).
units           lj
dimension       $2
atom_style      sphere
boundary        p p p
comm_modify     vel yes
read_data       \${data}
variable        data_mass equal mass(all)
print           "data file total mass = \${data_mass}"
# granrheo's grains all have mass 1 (the data file's densities give it; this holds it whatever
# a LAMMPS version makes of a 2D density).
set             group all mass 1.0
pair_style      $LAMMPS_PAIR
pair_coeff      * *
neighbor        0.3 bin
neigh_modify    delay 0 every 1 check yes
timestep        $DT
variable        Ly equal \$(ly)
variable        tilt equal 1.0*(1.0-cos(0.01*time))*\${Ly}
variable        tilt_rate equal 1.0*0.01*sin(0.01*time)*\${Ly}
fix             shear all deform 1 xy variable v_tilt v_tilt_rate remap v flip yes
fix             integrate all nve/sphere$([[ -n $FRICTION && $2 -eq 2 ]] && echo " disc")
EOF
  if [[ $2 -eq 2 ]]; then echo "fix             plane all enforce2d" >>"$1"; fi
  cat >>"$1" <<EOF
compute         contact_pressure all pressure NULL virial
thermo_style    custom step time c_contact_pressure[4] pxy
thermo_modify   format float %.10g
thermo          $OUTPUT_EVERY
run             \${steps}
EOF
}

# max and mean of column `name` of a CSV file, as "max mean"
csv_stats() {  # $1 = file, $2 = column name
  awk -F, -v name="$2" '
    NR == 1 { for (i = 1; i <= NF; ++i) if ($i == name) c = i; next }
    { v = $c; if (n == 0 || v > max) max = v; sum += v; ++n }
    END { printf "%.4g %.4g\n", max, sum / n }' "$1"
}

# the thermo block of a LAMMPS log as CSV: step,minus_pxy_contact
lammps_thermo_csv() {
  awk 'BEGIN { print "step,minus_pxy" }
       /^ *Step / { on = 1; next }
       /^Loop time/ { on = 0 }
       on && $1 ~ /^[0-9]+$/ { print $1 "," (-$3) }' "$1"
}

# largest |position difference| between the data file and granrheo's step-0 frame, by id
compare_start() {  # $1 = data file, $2 = trajectory.xyz
  awk 'FNR == 1 { file++ }
       file == 1 && /^Atoms/ { atoms = 1; next }
       file == 1 && /^Velocities/ { atoms = 0 }
       file == 1 && atoms && NF == 7 { x[$1] = $5; y[$1] = $6; z[$1] = $7; n++ }
       file == 2 && FNR == 1 { frame_n = $1 }
       file == 2 && FNR > 2 && FNR <= frame_n + 2 {
         id = $6 + 1; d = 0
         for (k = 0; k < 3; ++k) {
           e = $(2 + k) - (k == 0 ? x[id] : (k == 1 ? y[id] : z[id]))
           if (e < 0) e = -e; if (e > d) d = e
         }
         if (d > worst) worst = d; seen++
       }
       END { if (seen != n) worst = "mismatch(" seen "/" n ")"; print worst }' "$1" "$2"
}

if [[ -n $FRICTION ]]; then
  LAMMPS_PAIR="gran/hooke/history 1.0 0.285714285714285714 2.0 1.0 0.5 1"
  LAW=(--set contact.law=linear-friction)
else
  LAMMPS_PAIR="gran/hooke 1.0 0.0 2.0 0.0 0.0 0"
  LAW=()
fi
mkdir -p "$OUT"
SUMMARY=()
echo "compare-lammps: N = $N, $STEPS steps, $REPEATS repeats, output every $OUTPUT_EVERY steps," \
  "one thread each; granrheo $("$GRANRHEO" --version | awk '{print $2}'), LAMMPS $LAMMPS_VERSION;" \
  "$(date -u +%Y-%m-%dT%H:%MZ), $(getconf _NPROCESSORS_ONLN) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
for system in $SYSTEMS; do
  dimension=${system%%:*}
  phi=${system##*:}
  name=${dimension}d-phi$phi
  dir=$OUT/$name
  mkdir -p "$dir"
  config=(--set system.dimension="$dimension" --set system.phi="$phi" --set system.n="$N"
    --set integrator.dt="$DT" "${LAW[@]}")
  if [[ -n $CORRECTIONS ]]; then config+=(--set integrator.velocity_corrections="$CORRECTIONS"); fi
  "$GRANRHEO" export-lammps "${config[@]}" --out "$dir/packing.data" --threads 1
  write_lammps_input "$dir/in.shear" "$dimension"

  granrheo_rates=() lammps_rates=() ratios=()
  for repeat in $(seq 1 "$REPEATS"); do
    run_dir=$dir/granrheo-$repeat
    extra=()
    if [[ $repeat -eq 1 ]]; then extra=(--set output.trajectory_every=$((STEPS + 1))); fi
    rm -rf "$run_dir"
    "$GRANRHEO" run "${config[@]}" --set shear.cycles="$CYCLES" --set shear.transient_cycles=0 \
      --set output.every="$OUTPUT_EVERY" "${extra[@]}" --threads 1 --quiet --out "$run_dir"
    granrheo_steps=$(jq -r .steps "$run_dir/summary.json")
    granrheo_wall=$(jq -r .wall_time_s "$run_dir/summary.json")
    granrheo_builds=$(jq -r .neighbor_builds "$run_dir/summary.json")
    log=$dir/lammps-$repeat.log
    lmp -nocite -screen none -log "$log" -var data "$dir/packing.data" -var steps "$STEPS" \
      -in "$dir/in.shear"
    lammps_wall=$(awk '/^Loop time of/ { print $4 }' "$log")
    lammps_steps=$(awk '/^Loop time of/ { print $9 }' "$log")
    lammps_builds=$(awk -F'= ' '/^Neighbor list builds/ { print $2 }' "$log")
    lammps_dangerous=$(awk -F'= ' '/^Dangerous builds/ { print $2 }' "$log")
    if [[ $granrheo_steps != "$STEPS" || $lammps_steps != "$STEPS" ]]; then
      echo "compare-lammps: step counts differ: granrheo $granrheo_steps, LAMMPS $lammps_steps" >&2
      exit 1
    fi
    g=$(awk -v s="$STEPS" -v w="$granrheo_wall" 'BEGIN { printf "%.1f", s / w }')
    l=$(awk -v s="$STEPS" -v w="$lammps_wall" 'BEGIN { printf "%.1f", s / w }')
    granrheo_rates+=("$g") lammps_rates+=("$l")
    ratios+=("$(awk -v g="$g" -v l="$l" 'BEGIN { printf "%.3f", g / l }')")
    printf '%s run %d: granrheo %8.1f steps/s (%d rebuilds), LAMMPS %8.1f steps/s (%d builds, %d dangerous)\n' \
      "$name" "$repeat" "$g" "$granrheo_builds" "$l" "$lammps_builds" "$lammps_dangerous"
  done
  ratio=$(printf '%s\n' "${ratios[@]}" | median)
  start_difference=$(compare_start "$dir/packing.data" "$dir/granrheo-1/trajectory.xyz")
  lammps_thermo_csv "$dir/lammps-1.log" >"$dir/lammps-1-stress.csv"
  read -r g_max g_mean < <(csv_stats "$dir/granrheo-1/timeseries.csv" S)
  read -r l_max l_mean < <(csv_stats "$dir/lammps-1-stress.csv" minus_pxy)
  data_mass=$(awk -F'= ' '/^data file total mass/ { print $2 }' "$dir/lammps-1.log")
  echo "$name: median granrheo/LAMMPS = $ratio; start positions differ by at most" \
    "$start_difference; shear stress max (mean): granrheo S $g_max ($g_mean)," \
    "LAMMPS -pxy contact $l_max ($l_mean); LAMMPS total mass from the data file $data_mass"
  SUMMARY+=("$(jq -n -c \
    --arg system "$name" --argjson dimension "$dimension" --argjson phi "$phi" \
    --argjson n "$N" --argjson steps "$STEPS" --argjson dt "$DT" --argjson repeats "$REPEATS" \
    --argjson output_every "$OUTPUT_EVERY" \
    --argjson corrections "$(jq .config.integrator.velocity_corrections "$dir/granrheo-1/summary.json")" \
    --arg lammps_pair "$LAMMPS_PAIR" \
    --argjson granrheo "$(printf '%s\n' "${granrheo_rates[@]}" | json_array)" \
    --argjson lammps "$(printf '%s\n' "${lammps_rates[@]}" | json_array)" \
    --argjson ratio "$ratio" --argjson granrheo_builds "$granrheo_builds" \
    --argjson lammps_builds "$lammps_builds" --argjson lammps_dangerous "$lammps_dangerous" \
    --arg start_difference "$start_difference" \
    --argjson g_max "$g_max" --argjson g_mean "$g_mean" \
    --argjson l_max "$l_max" --argjson l_mean "$l_mean" --arg data_mass "$data_mass" \
    --arg lammps_version "$LAMMPS_VERSION" --arg date "$(date -u +%Y-%m-%dT%H:%M:%SZ)" \
    '{benchmark: "compare-lammps", system: $system, dimension: $dimension, phi: $phi, n: $n,
      steps: $steps, dt: $dt, repeats: $repeats, output_every: $output_every, threads: 1,
      granrheo_velocity_corrections: $corrections, lammps_pair_style: $lammps_pair,
      granrheo_steps_per_s: $granrheo, lammps_steps_per_s: $lammps,
      median_ratio_granrheo_over_lammps: $ratio,
      granrheo_neighbor_builds: $granrheo_builds, lammps_neighbor_builds: $lammps_builds,
      lammps_dangerous_builds: $lammps_dangerous, start_position_difference: $start_difference,
      granrheo_S_max: $g_max, granrheo_S_mean: $g_mean,
      lammps_minus_pxy_contact_max: $l_max, lammps_minus_pxy_contact_mean: $l_mean,
      lammps_data_total_mass: $data_mass, lammps_version: $lammps_version, date: $date}')")
done
for line in "${SUMMARY[@]}"; do echo "json: $line"; done
