#!/usr/bin/env bash
# Builds the Google Benchmark programs (tools/bench/) and prints one Markdown table: basis
# evaluation per sample, kinematics per frame, and whole fits of synthetic clips (each fit in its
# own process, so its peak memory is its own). Raw JSON goes to build/bench/.
#
#   tools/bench/bench.sh            every case: 5, 20 and 60 s at 60 and 120 Hz, each method
#   tools/bench/bench.sh --quick    the 5 s clips only
#   tools/bench/bench.sh --filter=REGEX   fit cases whose name (fit/METHOD/Ns/RHz) matches
#   tools/bench/bench.sh --process [ARGS]  whole `wavefit fit` processes instead (the speed targets'
#                                    measure): tools/bench/bench_process.py ARGS, e.g. --baseline=BIN
set -euo pipefail
cd "$(dirname "$0")/../.."
if [ "${1:-}" = "--process" ]; then
  shift
  source tools/setup.sh
  wavefit_install_packages "${WAVEFIT_PACKAGES[@]}"
  wavefit_build build >/dev/null
  exec /usr/bin/python3 tools/bench/bench_process.py "$@"
fi
filter='^fit/'
for arg in "$@"; do
  case "$arg" in
    --quick) filter='^fit/.*/5s/' ;;
    --filter=*) filter="${arg#--filter=}" ;;
    *) echo "bench.sh: unknown argument '$arg' (use --quick or --filter=REGEX)" >&2; exit 2 ;;
  esac
done
source tools/setup.sh
wavefit_install_packages "${WAVEFIT_PACKAGES[@]}"
wavefit_build build -DWAVEFIT_BUILD_BENCHMARKS=ON >/dev/null
out=build/bench
rm -rf "$out"
mkdir -p "$out"
build/bin/bench_basis --benchmark_format=json --benchmark_out="$out/micro_basis.json" >/dev/null
build/bin/bench_kinematics --benchmark_format=json --benchmark_out="$out/micro_kinematics.json" >/dev/null
n=0
while read -r name; do
  [[ "$name" =~ $filter ]] || continue
  n=$((n + 1))
  echo "bench.sh: $name" >&2
  build/bin/bench_fit --benchmark_filter="^${name}/" --benchmark_format=json \
    --benchmark_out="$out/fit_$(printf %02d $n).json" >/dev/null
  [ -s "$out/fit_$(printf %02d $n).json" ] || { echo "bench.sh: $name did not run" >&2; exit 1; }
done < <(build/bin/bench_fit --benchmark_list_tests | sed 's|/iterations:.*||')
[ $n -gt 0 ] || { echo "bench.sh: no fit case matches '$filter'" >&2; exit 2; }
/usr/bin/python3 tools/bench/bench_table.py "$out"
