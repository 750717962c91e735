#!/usr/bin/env bash
# Detection quality of the data-quality report on synthetic clips with known corruption: 5 s
# 60 Hz clips of the shipped performer (1 mm noise, about 9 % occluded), 6 label swaps of
# --swap_s and 1 % outliers of a size that changes with the seed, fitted with each
# --robust_loss given; prints tools/scripts/score_data_quality.py's table per loss. The loss `default`
# leaves --robust_loss unset, the default fit (given explicitly, the loss applies to the per-frame
# IK too). With KEEP_DIR set, the clips and fits are kept there instead of a temporary folder.
#
#   tools/bench/bench_data_quality.sh [BUILD_DIR] [SEEDS] [LOSSES] [SWAP_S]
#   e.g. tools/bench/bench_data_quality.sh build "1 2 3 4 5 6" "default none" 0.2
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
seeds=${2:-1 2 3 4 5 6}
losses=${3:-default none}
swap_s=${4:-0.2}
wavefit=$build/bin/wavefit
model=$root/configs/models/performer.urdf
markerset=$root/configs/markersets/performer_cmu41.csv
if [[ -n "${KEEP_DIR:-}" ]]; then
  work=$KEEP_DIR
  mkdir -p "$work"
else
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
fi
sizes=(60 100 150 200 250 300)
for seed in $seeds; do
  size=${sizes[$(( (seed - 1) % ${#sizes[@]} ))]}
  "$wavefit" synth --model="$model" --markerset="$markerset" --out="$work/s$seed" --noise_mm=1 --occlusion_rate=0.5 \
    --label_swaps=6 --swap_s="$swap_s" --outlier_fraction=0.01 --outlier_mm="$size" --seed="$seed" > /dev/null
done
for loss in $losses; do
  echo "robust_loss=$loss, swaps of ${swap_s} s, outliers 60-300 mm"
  loss_flag=()
  [[ "$loss" == default ]] || loss_flag=(--robust_loss="$loss")
  pairs=()
  for seed in $seeds; do
    "$wavefit" fit --markers="$work/s$seed/markers.trc" --model="$model" --markerset="$markerset" \
      --out="$work/f$seed-$loss" "${loss_flag[@]}" > /dev/null 2>&1
    pairs+=("$work/s$seed/synth.json" "$work/f$seed-$loss/report.json")
  done
  python3 "$root/tools/scripts/score_data_quality.py" --markerset="$markerset" "${pairs[@]}" | sed "s|$work/||"
  echo
done
