#!/usr/bin/env bash
# Installs what is missing, builds, and runs wavefit's main job on the bundled example.
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/setup.sh
wavefit_install_packages "${WAVEFIT_PACKAGES[@]}"
wavefit_build build
out=build/demo
mkdir -p "$out"
bin=build/bin/wavefit

echo "== The multiresolution basis: cubic B-splines and wavelets of level 3 (paper Fig. 2)"
"$bin" basis --degree=3 --level=3 --samples=401 > "$out/basis_level3_samples.csv"
"$bin" basis --degree=3 --level=3 --matrix=Q > "$out/basis_level3_Q.csv"
echo "wrote $out/basis_level3_samples.csv (t, then every B-spline and wavelet of V^3(3))"
echo "wrote $out/basis_level3_Q.csv (the wavelet matrix Q^3, columns at unit L2 norm)"
echo
echo "Results are in $out/"
