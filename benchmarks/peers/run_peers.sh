#!/usr/bin/env bash
# Runs LAMMPS and LIGGGHTS (Debian's lmp and liggghts) on the paper scene's particles and our
# matching executable on the same particles, same parameters, same number of steps, one core,
# and prints one table: per-step times, ours, the ratio (peer / ours), and for the LAMMPS dipole
# runs the RMS force error against a converged ewald/dipole run on the initial configuration.
#
#   benchmarks/peers/run_peers.sh [build dir = build] [steps = 1000] [seed = 1] [points.csv]
#
# The contact scenes run 10 x steps (they are cheap, and the CPU clock of a whole peer process
# resolves 1 ms).
#
# MRFLUID_PEER_ROUNDS=k (default 1) times the whole set k times, in turn, and keeps each entry's
# smallest: on a shared machine whose speed drifts from minute to minute, the best of a few
# rounds is what the code costs, and the ratios are of those.
#
# With points.csv, the LAMMPS dipole rows are also written there (peer, s_per_simulated_ms at
# dt = 1e-7 s, rms_force_error) for benchmarks/plot_speed_error.py.
#
# Needs: apt-get install lammps liggghts; the peer_scene target built in the build dir.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:-build}" && pwd)
steps=${2:-1000}
seed=${3:-1}
points=${4:-}
[ -n "$points" ] && points=$(cd "$(dirname "$points")" && pwd)/$(basename "$points")
warmup=$((steps / 10))
ours="$build/benchmarks/peer_scene"
rounds=${MRFLUID_PEER_ROUNDS:-1}
export OMP_NUM_THREADS=1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
"$ours" data dipole.data "$seed" dipole
"$ours" data sphere.data "$seed" sphere

# CPU time per step [us] of a peer command (its arguments; "-var steps N" is appended): the
# process CPU time (user + sys) of a run with the timed steps less that of the same run with
# none, over the steps. CPU time, not wall time, because the machine is shared (as ours:
# benchmarks/cpu_time.hpp).
cpu_s() { local TIMEFORMAT='%U %S'; { time "$@" > /dev/null 2>&1; } 2>&1 | awk '{print $1 + $2}'; }
peer_us() {
  local with without
  with=$(cpu_s "$@" -var steps "$steps")
  without=$(cpu_s "$@" -var steps 0)
  awk -v a="$with" -v b="$without" -v n="$steps" 'BEGIN{printf "%.3f", 1e6 * (a - b) / n}'
}
have() { command -v "$1" > /dev/null; }
# best[key]: the smallest value a command printed for `key` over the rounds so far.
declare -A best
measure() {
  local key=$1 value
  shift
  value=$("$@")
  if [[ -z "${best[$key]:-}" ]] || awk -v a="$value" -v b="${best[$key]}" 'BEGIN{exit !(a + 0 < b + 0)}'; then
    best[$key]=$value
  fi
}
lammps_contacts() { peer_us lmp -var data sphere.data -var warmup "$warmup" -var shear "$1" -in "$here/in.lammps_contacts" -log none; }
liggghts_contacts() {
  peer_us liggghts -var data sphere.data -var warmup "$warmup" -var shear "$1" -in "$here/in.liggghts_contacts" -log none
}
# Dipole runs: kspace rc gewald kxy kz (a name for the dump); the settings are hand-set and
# their error measured here (automatic ewald/dipole parameters with the slab correction are far off).
lammps_dipoles() {
  local args=(-var data dipole.data -in "$here/in.lammps_dipoles" -log none -var warmup "$warmup" -var kspace "$1")
  [ "$1" != none ] && args+=(-var rc "$2" -var gewald "$3" -var kxy "$4" -var kz "$5")
  lmp "${args[@]}" -var steps 0 -var dump 1 -var tag "$6" > /dev/null
  peer_us lmp "${args[@]}"
}
ours_us() { "$ours" time "$1" "$steps" "$seed" | awk '{print $2}'; }

rows=()
row() { rows+=("$1|$2|$3|$4|$5|$6"); }  # scene | peer | peer us | ours model | ours us | error

if have lmp; then
  lmp -var data dipole.data -in "$here/in.lammps_dipoles" -log none -var kspace ewald -var rc 4.5e-5 \
    -var gewald 9e4 -var kxy 12 -var kz 36 -var steps 0 -var dump 1 -var tag reference > /dev/null
fi
error_of() { [ -f "forces.$1.dump" ] && /usr/bin/python3 "$here/force_error.py" forces.reference.dump "forces.$1.dump" | awk '{printf "%.2g", $2}' || echo "-"; }

# One round times every entry once; the rounds repeat the whole set, so that a slow minute of a
# drifting machine costs one round of several entries rather than every round of one.
dipole_steps=$steps
ours_contacts=(contacts_still contacts_still_untallied contacts_shear contacts_shear_untallied
  contacts_shear_streaming contacts_shear_streaming_untallied)
for ((round = 0; round < rounds; round++)); do
  steps=$((10 * dipole_steps))
  warmup=$((steps / 10))
  for mode in "${ours_contacts[@]}"; do measure "ours:$mode" ours_us "$mode"; done
  for shear in 0 1; do
    if have lmp; then measure "lammps:$shear" lammps_contacts $shear; fi
    if have liggghts; then measure "liggghts:$shear" liggghts_contacts $shear; fi
  done
  steps=$dipole_steps
  warmup=$((steps / 10))
  if have lmp; then
    measure ours:dipoles_cutoff ours_us dipoles_cutoff
    measure ours:dipoles_cutoff_tabulated ours_us dipoles_cutoff_tabulated
    measure ours:dipoles_slab ours_us dipoles_slab
    measure lammps:cut lammps_dipoles none 0 0 0 0 cut
    measure lammps:ewald_coarse lammps_dipoles ewald 3e-5 8e4 6 18 ewald_coarse
    measure lammps:ewald_fine lammps_dipoles ewald 3e-5 9.2e4 8 24 ewald_fine
    measure lammps:pppm lammps_dipoles pppm 3e-5 9.2e4 16 48 pppm
  fi
  measure ours:paper ours_us paper
  measure ours:paper_k1 ours_us paper_k1
done

for shear in 0 1; do
  scene=$([ $shear = 0 ] && echo contacts_still || echo contacts_shear)
  if have lmp; then
    row "$scene" "LAMMPS gran/hooke/history" "${best[lammps:$shear]}" "$scene" "${best[ours:$scene]}" "-"
    row "$scene" "LAMMPS gran/hooke/history" "${best[lammps:$shear]}" "${scene}_untallied" "${best[ours:${scene}_untallied]}" "-"
  fi
  if have liggghts; then
    row "$scene" "LIGGGHTS hooke/stiffness" "${best[liggghts:$shear]}" "$scene" "${best[ours:$scene]}" "-"
    row "$scene" "LIGGGHTS hooke/stiffness" "${best[liggghts:$shear]}" "${scene}_untallied" "${best[ours:${scene}_untallied]}" "-"
    if [ $shear = 1 ]; then
      for mode in contacts_shear_streaming contacts_shear_streaming_untallied; do
        row "$scene" "LIGGGHTS hooke/stiffness" "${best[liggghts:1]}" "$mode" "${best[ours:$mode]}" "-"
      done
    fi
  fi
done
if have lmp; then
  row dipoles "LAMMPS lj/cut/dipole/cut 3 d" "${best[lammps:cut]}" dipoles_cutoff "${best[ours:dipoles_cutoff]}" "$(error_of cut)"
  row dipoles "LAMMPS lj/cut/dipole/cut 3 d" "${best[lammps:cut]}" dipoles_cutoff_tabulated \
    "${best[ours:dipoles_cutoff_tabulated]}" "$(error_of cut)"
  row dipoles "LAMMPS ewald/dipole slab, rc 3 d, k 6x6x18" "${best[lammps:ewald_coarse]}" dipoles_slab \
    "${best[ours:dipoles_slab]}" "$(error_of ewald_coarse)"
  row dipoles "LAMMPS ewald/dipole slab, rc 3 d, k 8x8x24" "${best[lammps:ewald_fine]}" dipoles_slab \
    "${best[ours:dipoles_slab]}" "$(error_of ewald_fine)"
  row dipoles "LAMMPS pppm/dipole slab, rc 3 d, mesh 16x16x48" "${best[lammps:pppm]}" dipoles_slab \
    "${best[ours:dipoles_slab]}" "$(error_of pppm)"
fi
paper=${best[ours:paper]}
paper1=${best[ours:paper_k1]}

echo "paper scene, seed $seed, $((10 * steps)) (contacts) and $steps (dipoles) steps after a tenth as many warm-up steps, one core, CPU time per step (best of $rounds), $(date -u +%FT%TZ), load $(cut -d' ' -f1-3 /proc/loadavg)"
printf "| %s | %s | %s | %s | %s | %s | %s |\n" scene peer "peer us/step" "ours (mode)" "ours us/step" "peer / ours" "peer RMS force error"
printf "|---|---|---|---|---|---|---|\n"
for r in "${rows[@]}"; do
  IFS='|' read -r scene peer pus mode mus err <<< "$r"
  ratio=$(awk -v a="$pus" -v b="$mus" 'BEGIN{printf "%.2f", a / b}')
  printf "| %s | %s | %s | %s | %s | %s | %s |\n" "$scene" "$peer" "$pus" "$mode" "$mus" "$ratio" "$err"
done
printf "| paper (full model) | - | - | paper (K = 80, extrapolated, near-field update) | %s | - | - |\n" "$paper"
printf "| paper (full model) | - | - | paper_k1 (K = 1) | %s | - | - |\n" "$paper1"
if [ -n "$points" ]; then
  echo "peer,s_per_simulated_ms,rms_force_error" > "$points"
  for r in "${rows[@]}"; do
    IFS='|' read -r scene peer pus mode mus err <<< "$r"
    [ "$scene" = dipoles ] && echo "\"${peer#LAMMPS }\",$(awk -v a="$pus" 'BEGIN{print a * 0.01}'),$err" >> "$points"
  done
fi
