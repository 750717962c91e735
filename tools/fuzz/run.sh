#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan+UBSan) into build-fuzz/ and, for each fuzzer:
#   1. runs its regression inputs (tools/fuzz/regressions/<fuzzer>/) once each;
#   2. fuzzes for its time budget from the seeds (tools/fuzz/seeds/<fuzzer>/, the shared data
#      when ../shared/data exists) and the corpus kept from earlier runs on this machine;
#   3. merges what it found into that kept corpus (-merge=1 keeps only inputs that add coverage),
#      ${XDG_CACHE_HOME:-$HOME/.cache}/wavefit-fuzz/<fuzzer>, outside the checkout, so a fresh
#      clone (CI) still starts where the last run on this machine stopped.
# Two fuzzers run at a time when there are two cores or more (each fuzzer uses one).
# Budgets: 240 s for each reader of capture and mapping files (C3D, TRC, marker map), 120 s for
# the marker-set CSV and coefficients.json, 60 s for the batch manifest and the contact schedule; WAVEFIT_FUZZ_SECONDS=N
# gives every fuzzer N seconds.
# Any crash, sanitizer report, leak, timeout or out-of-memory fails the script; the input is kept
# in build-fuzz/findings/. Called by .ci/run; run from the repository root.
set -euo pipefail
cd "$(dirname "$0")/../.."

command -v clang++ >/dev/null || {
  source tools/setup.sh
  wavefit_install_packages clang
}
cmake -S tools/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build-fuzz -j"$(nproc)"

FUZZERS=(c3d trc marker_map marker_set trajectory_json manifest contact_schedule npz)
declare -A FUZZ_SECONDS=([c3d]=240 [trc]=240 [marker_map]=240 [marker_set]=120 [trajectory_json]=120 [manifest]=60 [contact_schedule]=60 [npz]=60)
if [ -n "${WAVEFIT_FUZZ_SECONDS:-}" ]; then
  for name in "${FUZZERS[@]}"; do FUZZ_SECONDS[$name]="$WAVEFIT_FUZZ_SECONDS"; done
fi
declare -A FUZZ_DICT=([c3d]="-dict=tools/fuzz/c3d.dict" [trajectory_json]="-dict=tools/fuzz/trajectory_json.dict")
# Inputs are capped so libFuzzer spends its time mutating structure rather than copying megabytes:
# the integer Sample01 C3Ds (156 KB) and the std_walking TRCs fit whole, larger seeds are cut.
declare -A FUZZ_MAX_LEN=([c3d]=160000 [trc]=100000 [marker_map]=4096 [marker_set]=4096 [trajectory_json]=8192 [manifest]=4096 [contact_schedule]=4096 [npz]=8192)
SHARED_DATA="$(cd .. && pwd)/shared/data"
declare -A SHARED_SEEDS=([c3d]='*.c3d' [trc]='*.trc' [marker_map]='*.csv')
CACHE="${XDG_CACHE_HOME:-$HOME/.cache}/wavefit-fuzz"

rm -rf build-fuzz/corpus build-fuzz/findings build-fuzz/logs
mkdir -p build-fuzz/findings build-fuzz/logs
for name in "${FUZZERS[@]}"; do
  mkdir -p "build-fuzz/corpus/$name" "$CACHE/$name"
  if [ -d "tools/fuzz/seeds/$name" ]; then cp tools/fuzz/seeds/"$name"/* "build-fuzz/corpus/$name/"; fi
  if [ -n "${SHARED_SEEDS[$name]:-}" ] && [ -d "$SHARED_DATA" ]; then
    find "$SHARED_DATA" -iname "${SHARED_SEEDS[$name]}" -exec cp {} "build-fuzz/corpus/$name/" \;
  fi
done
cp configs/markersets/*.csv build-fuzz/corpus/marker_set/
[ -d "$SHARED_DATA" ] || echo "wavefit: ../shared/data not found; fuzzing from the committed seeds only"

export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

# run_fuzzer NAME: the three steps above, output in build-fuzz/logs/NAME.log; false on a finding.
run_fuzzer() {
  local name="$1"
  local bin="build-fuzz/bin/${name}_fuzzer"
  local options=(-timeout=10 -rss_limit_mb=2048 -max_len="${FUZZ_MAX_LEN[$name]}" ${FUZZ_DICT[$name]:-})
  {
    if compgen -G "tools/fuzz/regressions/$name/*" >/dev/null; then
      echo "-- regression inputs"
      "$bin" "${options[@]}" -artifact_prefix="build-fuzz/findings/$name-" tools/fuzz/regressions/"$name"/* || return 1
    fi
    echo "-- fuzzing for ${FUZZ_SECONDS[$name]} s"
    # New inputs go to the first folder; the kept corpus is read as well.
    "$bin" "${options[@]}" -max_total_time="${FUZZ_SECONDS[$name]}" -print_final_stats=1 \
      -artifact_prefix="build-fuzz/findings/$name-" "build-fuzz/corpus/$name" "$CACHE/$name" || return 1
    echo "-- merging into $CACHE/$name"
    "$bin" "${options[@]}" -merge=1 "$CACHE/$name" "build-fuzz/corpus/$name" || return 1
  } >"build-fuzz/logs/$name.log" 2>&1
}

# fuzz_lane NAME...: runs the fuzzers one after the other, noting the ones that found something.
fuzz_lane() {
  local name
  for name in "$@"; do
    local start=$SECONDS
    if run_fuzzer "$name"; then
      echo "-- ${name}_fuzzer: $(grep -Eo 'Done [0-9]+ runs in [0-9]+ second\(s\)' "build-fuzz/logs/$name.log" | tail -n 1)," \
        "$(find "$CACHE/$name" -type f | wc -l) inputs kept; $((SECONDS - start)) s"
    else
      echo "$name" >>build-fuzz/failed
      echo "-- ${name}_fuzzer FOUND A PROBLEM; last lines of build-fuzz/logs/$name.log:"
      tail -n 40 "build-fuzz/logs/$name.log"
    fi
  done
}

rm -f build-fuzz/failed
start=$SECONDS
# Lanes of equal length (540 s each with the default budgets).
if [ "$(nproc)" -ge 2 ]; then
  fuzz_lane c3d marker_map manifest &
  lane=$!
  fuzz_lane trc marker_set trajectory_json contact_schedule
  wait "$lane"
else
  fuzz_lane "${FUZZERS[@]}"
fi
echo "-- fuzzing took $((SECONDS - start)) s in all"
if [ -f build-fuzz/failed ]; then
  echo "wavefit: error: fuzzers found problems: $(tr '\n' ' ' <build-fuzz/failed)(inputs in build-fuzz/findings/)" >&2
  exit 1
fi
