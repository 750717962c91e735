#!/usr/bin/env bash
# Runs the physics fits of tools/bench/README.md, "Physical terms" (CMU 85_02 on the G1 and H1 profiles with their physical terms
# off and on, Hamner running on the performer without and with foot contact) and prints the
# table there from their report.json files, so that a change of the solver's defaults shows
# what it does to the feet. Needs build/bin/wavefit and ../shared/data; fits go to build/physics/.
#
#   tools/bench/physics_table.sh             all six fits
#   tools/bench/physics_table.sh g1 hamner   only those robots' rows (g1, h1, hamner)
#   WAVEFIT_FIT_ARGS="--robust_loss=none" tools/bench/physics_table.sh g1   extra flags for every fit
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=build/bin/wavefit
data=../shared/data
[ -x "$bin" ] || { echo "physics_table.sh: $bin is missing: build it first (cmake --build build --target wavefit)" >&2; exit 2; }
[ -d "$data" ] || { echo "physics_table.sh: $data is missing (the CMU and Hamner captures)" >&2; exit 2; }
robots=("$@")
[ ${#robots[@]} -gt 0 ] || robots=(g1 h1 hamner)
out=build/physics
mkdir -p "$out"
cmu="--markers=$data/c3d/cmu/85_02.c3d"
hamner="--markers=$data/opensim/hamner_running/subject02_running.trc --model=configs/models/performer.urdf --markerset=configs/markersets/performer_hamner.csv"
extra=${WAVEFIT_FIT_ARGS:-}
rows=()
fit() {  # NAME LABEL ARGS...
  local name=$1 label=$2
  shift 2
  echo "physics_table.sh: $name" >&2
  # shellcheck disable=SC2086
  if ! "$bin" fit "$@" $extra --out="$out/$name" >"$out/$name.log" 2>&1; then
    echo "physics_table.sh: the fit $name failed; see $out/$name.log" >&2
    exit 1
  fi
  rows+=("$label=$out/$name/report.json")
}
for robot in "${robots[@]}"; do
  case "$robot" in
    g1 | h1)
      flags="--flagfile=configs/robots/unitree_$robot/cmu41.flags"
      # shellcheck disable=SC2086
      fit "${robot}_off" "${robot^^}, profile with \`--foot_contact=none --self_collision=none\` (before)" \
        $flags $cmu --foot_contact=none --self_collision=none
      # shellcheck disable=SC2086
      fit "$robot" "${robot^^}, profile (after)" $flags $cmu
      ;;
    hamner)
      # shellcheck disable=SC2086
      fit hamner "Hamner, performer, default fit (before)" $hamner
      # shellcheck disable=SC2086
      fit hamner_contact "Hamner, \`--foot_contact=auto --foot_slide_weight=100\` (after)" \
        $hamner --foot_contact=auto --foot_slide_weight=100
      ;;
    *) echo "physics_table.sh: unknown robot '$robot' (use g1, h1 or hamner)" >&2; exit 2 ;;
  esac
done
[ -z "$extra" ] || echo "extra flags for every fit: $extra"
/usr/bin/python3 - "${rows[@]}" <<'EOF'
import json, sys

print("| fit | stance foot slide, cm: mean (worst) | ground penetration, mm | floating in stance, mm "
      "| self-penetration, mm | velocity violations | marker RMS, mm |")
print("|---|---|---|---|---|---|---|")
for arg in sys.argv[1:]:
    label, path = arg.rsplit("=", 1)
    with open(path) as f:
        report = json.load(f)
    p = report["physics"]
    pair = p.get("self_penetration_pair") or []
    self_mm = "%.1f" % p["worst_self_penetration_mm"] + (" (%s, %s)" % tuple(pair) if pair else "")
    print("| %s | %.2f (%.2f), %d stances | %.1f | %.1f | %s | %d | %.2f |" % (
        label, p["mean_stance_slide_cm"], p["worst_stance_slide_cm"], len(p["stances"]),
        p["worst_ground_penetration_mm"], p["worst_stance_floating_mm"], self_mm,
        p["velocity_violations"], 1000 * report["marker_rms_m"]))
EOF
