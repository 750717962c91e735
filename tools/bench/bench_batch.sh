#!/usr/bin/env bash
# Throughput of `wavefit batch` over a library of synthetic clips of the shipped performer (38
# DOF, CMU 41 markers; 1 mm noise, occlusion gaps), fitted with the `wavefit fit` defaults, once
# per --jobs value. Prints one table row per run: clips, frames, wall seconds, frames per wall
# second, CPU seconds of all the fits (user + system, from /usr/bin/time: less sensitive than
# wall time to other jobs on the machine), CPU ms per frame, and the load average before the
# run; then whether the summaries agree apart from the time column, and a projection of a
# library of LIBRARY_CLIPS clips of LIBRARY_SECONDS s at LIBRARY_RATE Hz onto 64 and 640 cores
# from the measured CPU ms per frame.
#
#   tools/bench/bench_batch.sh                         40 clips of 5-30 s at 60 Hz, --jobs=1 and 2
#   BENCH_CLIPS=8 BENCH_MAX_S=10 tools/bench/bench_batch.sh   a quick look
#   BENCH_JOBS="1 2 4" BENCH_RATE=120 BENCH_OUT=DIR (default build/bench_batch)
#   LIBRARY_CLIPS=2600 LIBRARY_SECONDS=16 LIBRARY_RATE=120 (the projection; CMU by default)
#
# Expects build/bin/wavefit (or WAVEFIT=path). The clips are made once and kept in $BENCH_OUT/library/.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${WAVEFIT:-build/bin/wavefit}
[ -x "$bin" ] || { echo "bench_batch.sh: build first (cmake --build build --target wavefit)" >&2; exit 1; }
out=${BENCH_OUT:-build/bench_batch}
clips=${BENCH_CLIPS:-40}
min_s=${BENCH_MIN_S:-5}
max_s=${BENCH_MAX_S:-30}
rate=${BENCH_RATE:-60}
jobs_list=${BENCH_JOBS:-1 2}
library_clips=${LIBRARY_CLIPS:-2600}
library_seconds=${LIBRARY_SECONDS:-16}
library_rate=${LIBRARY_RATE:-120}
model=(--model=configs/models/performer.urdf --markerset=configs/markersets/performer_cmu41.csv)

# The library: durations evenly spread over [min_s, max_s], each clip its own seed.
library="$out/library"
mkdir -p "$library"
manifest="$library/manifest.csv"
if [ ! -f "$manifest.done" ] || [ "$(cat "$manifest.done")" != "$clips $min_s $max_s $rate" ]; then
  rm -rf "$library"
  mkdir -p "$library"
  echo "clip,markers" > "$manifest.tmp"
  for ((i = 0; i < clips; i++)); do
    duration=$(awk -v a="$min_s" -v b="$max_s" -v i="$i" -v n="$clips" \
      'BEGIN { printf "%.2f", (n > 1 ? a + (b - a) * i / (n - 1) : a) }')
    name=$(printf 'clip%03d' "$i")
    "$bin" synth "${model[@]}" --duration="$duration" --synth_rate="$rate" --noise_mm=1 --occlusion_rate=0.2 \
      --seed=$((i + 1)) --out="$library/$name" > /dev/null
    echo "$name,$name/markers.trc" >> "$manifest.tmp"
  done
  mv "$manifest.tmp" "$manifest"
  echo "$clips $min_s $max_s $rate" > "$manifest.done"
fi

printf '| --jobs | clips | frames | wall s | frames / wall s | CPU s | CPU ms / frame | load before |\n'
printf '|---:|---:|---:|---:|---:|---:|---:|---:|\n'
cpu_ms_first=""
for jobs in $jobs_list; do
  run="$out/jobs$jobs"
  rm -rf "$run"
  load=$(cut -d' ' -f1 /proc/loadavg)
  set +e
  /usr/bin/time -f '%e %U %S' -o "$out/time_jobs$jobs.txt" \
    "$bin" batch --manifest="$manifest" "${model[@]}" --out="$run" --jobs="$jobs" > "$out/batch_jobs$jobs.log" 2>&1
  status=$?
  set -e
  [ "$status" -eq 0 ] || { echo "bench_batch.sh: the batch with --jobs=$jobs failed (see $out/batch_jobs$jobs.log)" >&2; exit 1; }
  read -r wall user sys < "$out/time_jobs$jobs.txt"
  frames=$(awk -F, 'NR > 1 && $12 == "ok" { n += $3 } END { print n + 0 }' "$run/summary.csv")
  row=$(awk -v j="$jobs" -v c="$clips" -v f="$frames" -v w="$wall" -v u="$user" -v s="$sys" -v l="$load" \
    'BEGIN { printf "| %d | %d | %d | %.1f | %.1f | %.1f | %.2f | %s |", j, c, f, w, f / w, u + s, 1000 * (u + s) / f, l }')
  echo "$row"
  [ -n "$cpu_ms_first" ] || cpu_ms_first=$(awk -v f="$frames" -v u="$user" -v s="$sys" 'BEGIN { printf "%.4f", 1000 * (u + s) / f }')
done

# Summaries without the time column (11, seconds) must not depend on --jobs.
first=""
for jobs in $jobs_list; do
  cut -d, -f1-10,12- "$out/jobs$jobs/summary.csv" > "$out/jobs$jobs/summary_untimed.csv"
  if [ -z "$first" ]; then
    first="$out/jobs$jobs/summary_untimed.csv"
  elif cmp -s "$first" "$out/jobs$jobs/summary_untimed.csv"; then
    echo "summary.csv with --jobs=$jobs: identical to the first run apart from the seconds column"
  else
    echo "summary.csv with --jobs=$jobs: DIFFERS from the first run (diff $first $out/jobs$jobs/summary_untimed.csv)"
  fi
done

awk -v ms="$cpu_ms_first" -v n="$library_clips" -v s="$library_seconds" -v r="$library_rate" 'BEGIN {
  frames = n * s * r; cpu_h = frames * ms / 1000 / 3600
  printf "\nprojection from %.2f CPU ms per frame (the first run): %d clips x %g s x %g Hz = %.2f M frames = %.1f CPU hours;\n", ms, n, s, r, frames / 1e6, cpu_h
  printf "one 64-core node: %.1f min; 10 such nodes (640 cores): %.1f min (perfect scaling, one fit per core, plus the longest clip)\n", cpu_h * 60 / 64, cpu_h * 60 / 640
}'
