#!/usr/bin/env bash
# Runs a paper scene at several polarizations over several seeds, then plots mean and spread.
#
#   bash examples/sweep_paper.sh [chain|shear] [duration_s] [extra flags for the scene...]
#
# chain: J = 0.1, 0.3, 0.5 T; shear: J = 0, 0.1, 0.3, 0.5 T; seeds 1, 2, 3. Outputs go to
# out/sweep_<scene>/J<J>_seed<seed>/, figures to out/sweep_<scene>/figures/. Build first
# (bash cmake/mrfluid.sh run, or cmake --build build/release); MRFLUID_BIN overrides the folder
# holding the executables. Runs two scenes at a time (one per core).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
scene=${1:-chain}
duration=${2:-1e-2}
shift $(( $# >= 2 ? 2 : $# )) || true
case "$scene" in
  chain) exe=paper_chain_formation; polarizations=(0.1 0.3 0.5) ;;
  shear) exe=paper_shear_flow; polarizations=(0 0.1 0.3 0.5) ;;
  *) echo "sweep_paper.sh: scene must be chain or shear, got '$scene'" >&2; exit 2 ;;
esac
bin=${MRFLUID_BIN:-$root/build/release/examples}
[[ -x "$bin/$exe" ]] || { echo "sweep_paper.sh: $bin/$exe not built (bash cmake/mrfluid.sh run)" >&2; exit 2; }
base="$root/out/sweep_$scene"
mkdir -p "$base"
folders=()
jobs=()
for J in "${polarizations[@]}"; do
  for seed in 1 2 3; do
    out="$base/J${J}_seed${seed}"
    folders+=("$out")
    "$bin/$exe" --polarization "$J" --seed "$seed" --duration "$duration" --output "$out" "$@" \
      >"$out.log" 2>&1 &
    jobs+=($!)
    if (( ${#jobs[@]} >= 2 )); then wait "${jobs[0]}"; jobs=("${jobs[@]:1}"); fi
  done
done
wait
python_bin=/usr/bin/python3; [[ -x $python_bin ]] || python_bin=python3
"$python_bin" "$root/examples/plot_paper.py" "${folders[@]}" --figures "$base/figures"
