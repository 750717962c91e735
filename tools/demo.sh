#!/usr/bin/env bash
# Installs what is missing, builds, and runs wavefit's main job on the bundled example: a real
# CMU capture (data/cmu_85_02.c3d) fitted with the shipped performer model by the paper's
# adaptive wavelet method and by the per-frame (sequential) IK baseline.
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/setup.sh
wavefit_install_packages "${WAVEFIT_PACKAGES[@]}"
wavefit_build build
out=build/demo
mkdir -p "$out"
bin=build/bin/wavefit
model=(--model=configs/models/performer.urdf --markerset=configs/markersets/performer_cmu41.csv)
clip=(--markers=data/cmu_85_02.c3d --end=3)

echo "== The multiresolution basis: cubic B-splines and wavelets of level 3 (paper Fig. 2)"
"$bin" basis --degree=3 --level=3 --samples=401 > "$out/basis_level3_samples.csv"
echo "wrote $out/basis_level3_samples.csv"

for method in wavelet sequential; do
  echo "== wavefit fit --method=$method on the first 3 s of data/cmu_85_02.c3d"
  extra=()
  [ "$method" = wavelet ] && extra=(--dump_jacobian="$out/wavelet_jacobian.txt")
  "$bin" fit "${clip[@]}" "${model[@]}" --method="$method" --out="$out/$method" "${extra[@]}"
done
echo "== wavefit fit --method=bspline --level=3 (the coarse basis alone, the paper's green curve)"
"$bin" fit "${clip[@]}" "${model[@]}" --method=bspline --level=3 --out="$out/bspline3"
echo "== wavefit fit --calibrate: the performer's bone lengths and marker offsets from the clip, then the fit"
"$bin" fit "${clip[@]}" "${model[@]}" --calibrate --out="$out/wavelet_calibrated"

echo "== Figures like the paper's (Fig. 2-6, active wavelets, per-marker errors)"
/usr/bin/python3 tools/scripts/plot_fit.py --out="$out/figures" --dof=r_elbow_flexion \
  --basis="$out/basis_level3_samples.csv" --jacobian="$out/wavelet_jacobian.txt" \
  "$out/sequential" "$out/bspline3" "$out/wavelet"

echo "== wavefit view: the wavelet and sequential fits side by side in one offline page"
"$bin" view --fit="$out/wavelet" --compare="$out/sequential" --out="$out/view.html"

echo
echo "== Summary (the nominal performer is not the subject: centimetres of model error remain until calibrated)"
/usr/bin/python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
print(f"{'method':<19} {'marker RMS mm':>14} {'max mm':>8} {'RMS jerk rad/s^3':>17} {'seconds':>8}")
for method in ("wavelet", "bspline3", "sequential", "wavelet_calibrated"):
    r = json.load(open(f"{out}/{method}/report.json"))
    print(f"{method:<19} {r['marker_rms_m']*1e3:14.2f} {r['max_error_m']*1e3:8.1f} "
          f"{r['rms_jerk_rad_s3']:17.1f} {r['total_seconds']:8.2f}")
PY
echo
echo "Results are in $out/: per method trajectory.csv (+ _vel, _acc), coefficients.json,"
echo "report.json and markers_fit.trc; figures in $out/figures/."
echo "The 3D viewer (open it in a browser, no network needed): $out/view.html"
