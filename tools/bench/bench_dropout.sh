#!/usr/bin/env bash
# The 2 s whole-arm dropout: how well each fit bridges a long gap of a whole limb. 5 s 60 Hz
# synthetic clips of the shipped performer (1 mm noise, about 9 % occluded) with one limb
# dropout of --dropout_s, seeds from 1 up, keeping the first CLIPS whose dropped limb is an arm
# (its name matches LIMB). Each clip is fitted with each flag set (separated by "|"; an empty
# set is the default fit). Prints one row per clip and fit, then the totals per fit:
#  - joint RMS against the truth over all frames and joints (the six base DOFs left out), deg;
#  - the worst joint's RMS, deg;
#  - the largest one-frame step of the fit, and of the truth over the same frames, among the DOFs
#    the fit's report bridged during the dropout (the prior, not the data, chose them there), deg;
#  - the worst limit violation the report gives for those bridged intervals.
#
#   tools/bench/bench_dropout.sh [BUILD_DIR] [CLIPS] [FLAG_SETS] [DROPOUT_S] [LIMB]
#   e.g. tools/bench/bench_dropout.sh build 12 "|--smooth_order=2|--gap_prior=acceleration" 2 shoulder
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
clips=${2:-12}
flag_sets=${3:-|--smooth_order=2|--gap_prior=acceleration}
dropout_s=${4:-2}
limb=${5:-shoulder}
wavefit=$build/bin/wavefit
model=$root/configs/models/performer.urdf
markerset=$root/configs/markersets/performer_cmu41.csv
[ -x "$wavefit" ] || { echo "bench_dropout.sh: $wavefit not found (build the wavefit target)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
IFS='|' read -r -a sets <<< "$flag_sets"
[ ${#sets[@]} -gt 0 ] || sets=("")
kept=()
seed=0
while [ ${#kept[@]} -lt "$clips" ]; do
  seed=$((seed + 1))
  [ $seed -le 1000 ] || { echo "bench_dropout.sh: fewer than $clips clips drop a limb matching '$limb'" >&2; exit 2; }
  "$wavefit" synth --model="$model" --markerset="$markerset" --out="$work/s$seed" --noise_mm=1 --occlusion_rate=0.5 \
    --limb_dropouts=1 --dropout_s="$dropout_s" --seed="$seed" > /dev/null
  if python3 -c 'import json, re, sys; d = json.load(open(sys.argv[1]))["dropouts"]; sys.exit(0 if d and re.search(sys.argv[2], d[0]["limb"]) else 1)' \
    "$work/s$seed/synth.json" "$limb"; then
    kept+=("$seed")
  else
    rm -rf "$work/s$seed"
  fi
done
args=()
for i in "${!sets[@]}"; do
  for seed in "${kept[@]}"; do
    # shellcheck disable=SC2086  # a flag set is several words
    "$wavefit" fit --markers="$work/s$seed/markers.trc" --model="$model" --markerset="$markerset" \
      --out="$work/f$seed-$i" ${sets[$i]} > "$work/f$seed-$i.log" 2>&1 ||
      { echo "bench_dropout.sh: the fit of seed $seed with '${sets[$i]}' failed:" >&2; tail -1 "$work/f$seed-$i.log" >&2; exit 1; }
    args+=("$i" "${sets[$i]:-default}" "$seed" "$work/s$seed" "$work/f$seed-$i")
  done
done
echo "${dropout_s} s dropout of an arm (limbs matching '$limb'), ${#kept[@]} clips (seeds ${kept[*]})"
python3 - "${args[@]}" <<'EOF'
import csv, json, math, sys


def table(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(x) for x in row] for row in rows[1:] if row]


def score(synth_dir, fit_dir):
    names, truth = table(synth_dir + "/truth.csv")
    fit_names, fit = table(fit_dir + "/trajectory.csv")
    if len(fit) != len(truth) or fit_names != names:
        raise SystemExit(f"bench_dropout.sh: {fit_dir}/trajectory.csv does not match {synth_dir}/truth.csv")
    joints = range(7, len(names))  # time, then the six base DOFs
    per_joint = [math.sqrt(sum((f[c] - t[c]) ** 2 for f, t in zip(fit, truth)) / len(fit)) for c in joints]
    rms = math.sqrt(sum(r * r for r in per_joint) / len(per_joint))
    with open(synth_dir + "/synth.json") as f:
        dropout = json.load(f)["dropouts"][0]
    with open(fit_dir + "/report.json") as f:
        bridged = json.load(f)["data_quality"]["bridged"]
    step = truth_step = violation = 0.0
    for b in bridged:
        start, end = max(b["start_frame"], dropout["start"]), min(b["end_frame"], dropout["end"])
        if start >= end:
            continue
        c = names.index(b["dof"])
        for k in range(start, end - 1):
            step = max(step, abs(fit[k + 1][c] - fit[k][c]))
            truth_step = max(truth_step, abs(truth[k + 1][c] - truth[k][c]))
        violation = max(violation, b["worst_limit_violation"])
    return {"rms": math.degrees(rms), "worst": math.degrees(max(per_joint)), "step": math.degrees(step),
            "truth_step": math.degrees(truth_step), "violation": violation}


argv = sys.argv[1:]
runs = {}
order = []
print("| fit | seed | joint RMS (deg) | worst joint (deg) | largest step in the gap (deg) | truth's (deg) | limit violation |")
print("|---|---|---|---|---|---|---|")
for i in range(0, len(argv), 5):
    index, name, seed, synth_dir, fit_dir = argv[i:i + 5]
    r = score(synth_dir, fit_dir)
    if index not in runs:
        order.append((index, name))
    runs.setdefault(index, {})[seed] = r
    print(f"| {name} | {seed} | {r['rms']:.2f} | {r['worst']:.2f} | {r['step']:.2f} | {r['truth_step']:.2f} | "
          f"{r['violation']:.3g} |")
print()
base = runs[order[0][0]]
print(f"| fit | mean joint RMS (deg) | worst clip (deg) | mean worst joint (deg) | largest step in the gap (deg) | "
      f"clips better / same / worse than {order[0][1]} (1 %) |")
print("|---|---|---|---|---|---|")
for index, name in order:
    rs = runs[index]
    n = len(rs)
    better = sum(1 for s, r in rs.items() if r["rms"] < 0.99 * base[s]["rms"])
    worse = sum(1 for s, r in rs.items() if r["rms"] > 1.01 * base[s]["rms"])
    print(f"| {name} | {sum(r['rms'] for r in rs.values()) / n:.2f} | {max(r['rms'] for r in rs.values()):.2f} | "
          f"{sum(r['worst'] for r in rs.values()) / n:.2f} | {max(r['step'] for r in rs.values()):.2f} | "
          f"{better} / {n - better - worse} / {worse} |")
EOF
