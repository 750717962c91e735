#!/usr/bin/env bash
# Long-clip benchmark: synthesises captures of the shipped performer (38 DOF, CMU 41
# markers) at 120 Hz, fits each with `wavefit fit` under /usr/bin/time -v and prints one table
# row per clip: frames, wall seconds, frames per wall second, CPU seconds (user + system; less
# sensitive than wall time to other jobs on the machine), frames per CPU second, peak RSS and
# peak RSS per frame.
#
#   tools/bench/bench_long.sh [DURATION_S ...]        default: 5 60 600
#   BENCH_FLAGS="--window_seconds=0" tools/bench/bench_long.sh 60   (extra fit flags, e.g. one window)
#   BENCH_OUT=DIR (default build/bench_long), BENCH_RATE=HZ (default 120)
#
# Rows are also appended to $BENCH_OUT/results.tsv; each fit's stderr (one progress line per
# window) and the time -v report are kept in $BENCH_OUT/<duration>s/. Expects build/bin/wavefit.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=build/bin/wavefit
[ -x "$bin" ] || { echo "bench_long.sh: build first (cmake --build build --target wavefit)" >&2; exit 1; }
out=${BENCH_OUT:-build/bench_long}
rate=${BENCH_RATE:-120}
flags=${BENCH_FLAGS:-}
model=(--model=configs/models/performer.urdf --markerset=configs/markersets/performer_cmu41.csv)
durations=("$@")
[ ${#durations[@]} -gt 0 ] || durations=(5 60 600)
mkdir -p "$out"
[ -f "$out/results.tsv" ] || printf 'duration_s\trate_hz\tflags\tframes\tseconds\tframes_per_s\tcpu_seconds\tframes_per_cpu_s\tpeak_rss_mb\tmb_per_frame\n' > "$out/results.tsv"
printf '%-8s %-6s %-24s %7s %8s %8s %8s %9s %11s %9s\n' duration rate flags frames seconds frames/s "CPU s" frames/CPUs "peak RSS MB" MB/frame
for duration in "${durations[@]}"; do
  dir="$out/${duration}s"
  mkdir -p "$dir"
  "$bin" synth "${model[@]}" --duration="$duration" --synth_rate="$rate" --noise_mm=0.5 --occlusion_rate=0.3 \
    --out="$dir/clip" > /dev/null
  # shellcheck disable=SC2086  # BENCH_FLAGS is a list of flags
  /usr/bin/time -v "$bin" fit --markers="$dir/clip/markers.trc" "${model[@]}" --out="$dir/fit" $flags \
    > "$dir/fit.stdout" 2> "$dir/fit.stderr"
  /usr/bin/python3 - "$dir" "$duration" "$rate" "$flags" "$out/results.tsv" <<'PY'
import json, re, sys
dir, duration, rate, flags, tsv = sys.argv[1:]
text = open(f"{dir}/fit.stderr").read()
rss_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", text).group(1))
wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): ([\d:.]+)", text).group(1)
seconds = 0.0
for part in wall.split(":"):
    seconds = seconds * 60 + float(part)
cpu = sum(float(re.search(rf"{kind} time \(seconds\): ([\d.]+)", text).group(1)) for kind in ("User", "System"))
frames = json.load(open(f"{dir}/fit/report.json"))["frames"]
rss_mb = rss_kb / 1024
row = [duration, rate, flags or "-", frames, f"{seconds:.1f}", f"{frames / seconds:.1f}", f"{cpu:.1f}",
       f"{frames / cpu:.1f}", f"{rss_mb:.0f}", f"{rss_mb / frames:.3f}"]
print(f"{row[0]:<8} {row[1]:<6} {row[2]:<24} {row[3]:>7} {row[4]:>8} {row[5]:>8} {row[6]:>8} {row[7]:>9} {row[8]:>11} "
      f"{row[9]:>9}")
with open(tsv, "a") as f:
    f.write("\t".join(str(x) for x in row) + "\n")
PY
done
