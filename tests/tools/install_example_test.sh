#!/usr/bin/env bash
# Installs wavefit from BUILD_DIR into a temporary prefix, builds tools/examples/custom_term
# against it with find_package(wavefit), fits the bundled clip with the example's own term and
# checks the marker RMS it prints. Usage: install_example_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >"$tmp/install.log" || { cat "$tmp/install.log"; exit 1; }
cmake -S "$src/tools/examples/custom_term" -B "$tmp/build" -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DCMAKE_BUILD_TYPE=Release >"$tmp/configure.log" 2>&1 || { cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp/build" -j2 >"$tmp/build.log" 2>&1 || { cat "$tmp/build.log"; exit 1; }
if grep -q "warning:" "$tmp/build.log"; then
  grep "warning:" "$tmp/build.log"
  echo "the example does not build warning-free"
  exit 1
fi
out=$("$tmp/build/custom_term" "$src/data/cmu_85_02.c3d" "$src/configs/models/performer.urdf" \
  "$src/configs/markersets/performer_cmu41.csv")
echo "$out"
if [[ ! "$out" =~ marker\ RMS\ ([0-9.]+)\ mm ]]; then
  echo "the example printed no marker RMS"
  exit 1
fi
# The uncalibrated performer fits this clip at about 30 mm; a broken term or fit is far off.
rms=${BASH_REMATCH[1]}
awk -v r="$rms" 'BEGIN { exit !(r > 20 && r < 40) }' || { echo "marker RMS $rms mm is not near 30 mm"; exit 1; }
# An application with a term of its own needs the fit library alone: not the analyses (CHOLMOD)
# nor the exporters.
needed=$(readelf -d "$tmp/build/custom_term" | grep NEEDED || true)
echo "$needed"
if echo "$needed" | grep -qE "libwavefit_(analysis|export|setup|synth|pipeline)|libcholmod"; then
  echo "custom_term links more than the fit library"
  exit 1
fi
echo "$needed" | grep -q "libwavefit_fit" || { echo "custom_term does not link libwavefit_fit"; exit 1; }
