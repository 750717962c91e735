#!/usr/bin/env bash
# Offsets from data, judged by the joint angles they give: per seed, an 8 s 30 Hz synthetic clip
# of the shipped performer with the CMU set (1 mm noise) and a 2 s standing trial in the neutral
# pose (every joint at 0, each off it by N(0, DEVIATION_DEG) as a subject stands; 1 mm noise).
# `wavefit markerset` places the set's markers from the links alone, without and with
# --neutral; each set then fits the clip (`fit --method=sequential` and the default `fit`), and
# the table gives the offsets within 1 cm of the truth and the joint RMS against the truth, also
# as a ratio to the true set's.
#
#   tools/bench/bench_markerset.sh [BUILD_DIR] [SEEDS] [DEVIATION_DEG]
#   e.g. tools/bench/bench_markerset.sh build "5 7 11 12 13" 0
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
seeds=${2:-5 7 11 12 13}
deviation=${3:-0}
wavefit=$build/bin/wavefit
model=$root/configs/models/performer.urdf
truth_set=$root/configs/markersets/performer_cmu41.csv
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

grep -v '^#' "$truth_set" | awk -F, 'NR == 1 { print "marker,link"; next } { print $1 "," $2 }' > "$work/links.csv"

# Joint RMS (deg) of a trajectory.csv against a truth.csv over the joint columns (after the 6
# base ones); offsets within 1 cm of the truth set (count of the set's markers).
cat > "$work/score.py" <<'EOF'
import csv, math, sys

def table(path):
    rows = [r for r in csv.reader(l for l in open(path) if not l.startswith('#'))]
    return rows[0], [[float(v) for v in r] for r in rows[1:]]

def joint_rms(fit, truth):
    names, q = table(fit)
    truth_names, t = table(truth)
    assert names == truth_names and len(q) == len(t), (fit, truth)
    columns = range(7, len(names))  # time, 6 base DOFs
    total = sum((a[c] - b[c]) ** 2 for a, b in zip(q, t) for c in columns)
    return math.degrees(math.sqrt(total / (len(q) * len(columns))))

def offsets(path):
    header, *rows = [r for r in csv.reader(l for l in open(path) if not l.startswith('#'))]
    return {r[0]: [float(v) for v in r[2:5]] for r in rows}

if sys.argv[1] == 'rms':
    print('%.3f' % joint_rms(sys.argv[2], sys.argv[3]))
else:
    truth, placed = offsets(sys.argv[2]), offsets(sys.argv[3])
    print(sum(math.dist(truth[m], placed[m]) < 0.01 for m in truth))
EOF

# The neutral standing trial's truth: every joint at 0 (inside every limit of the performer).
cat > "$work/neutral.py" <<'EOF'
import csv, random, sys
names = next(csv.reader(open(sys.argv[1])))
rng = random.Random(int(sys.argv[2]))
deviation = float(sys.argv[3]) * 3.141592653589793 / 180
pose = {n: 0.0 for n in names[1:]}
pose['base_rz'], pose['base_z'] = 0.4, 0.93
for n in names[7:]:
    pose[n] = rng.gauss(0, deviation) if deviation > 0 else 0.0
print(','.join(names))
for k in range(61):
    print(','.join(['%.12g' % (k / 30)] + ['%.9f' % pose[n] for n in names[1:]]))
EOF

printf '%-5s %-14s %9s %13s %6s %13s %6s\n' seed set "<=1 cm" "sequential" "ratio" "fit (deg)" "ratio"
for seed in $seeds; do
  s=$work/s$seed
  "$wavefit" synth --model="$model" --markerset="$truth_set" --duration=8 --synth_rate=30 --noise_mm=1 --seed="$seed" \
    --out="$s/moving" > /dev/null
  python3 "$work/neutral.py" "$s/moving/truth.csv" "$seed" "$deviation" > "$s/neutral_truth.csv"
  "$wavefit" synth --model="$model" --markerset="$truth_set" --truth="$s/neutral_truth.csv" --noise_mm=1 \
    --seed=$((seed + 1000)) --out="$s/neutral" > /dev/null
  "$wavefit" markerset --markers="$s/moving/markers.trc" --model="$model" --links="$work/links.csv" \
    --out="$s/links_only.csv" > /dev/null 2>&1
  "$wavefit" markerset --markers="$s/moving/markers.trc" --model="$model" --links="$work/links.csv" \
    --neutral="$s/neutral/markers.trc" --out="$s/with_neutral.csv" > /dev/null 2>&1
  declare -A base=()
  for set in true links_only with_neutral; do
    file=$truth_set
    [ "$set" = true ] || file=$s/$set.csv
    within=$(python3 "$work/score.py" offsets "$truth_set" "$file")
    line=$(printf '%-5s %-14s %6s/41' "$seed" "$set" "$within")
    for method in sequential wavelet; do
      "$wavefit" fit --method="$method" --markers="$s/moving/markers.trc" --model="$model" --markerset="$file" \
        --out="$s/fit_${set}_$method" > /dev/null 2>&1
      rms=$(python3 "$work/score.py" rms "$s/fit_${set}_$method/trajectory.csv" "$s/moving/truth.csv")
      [ "$set" = true ] && base[$method]=$rms
      line+=$(printf ' %13s %6s' "$rms" "$(python3 -c "print('%.2f' % ($rms / ${base[$method]}))")")
    done
    echo "$line"
  done
done
