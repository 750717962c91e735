#!/usr/bin/env bash
# The README's robot-stage table: CMU 85_02 (the whole clip) on the G1 and H1 profiles, first stage
# only (--robot_stage=off) and with the robot stage, each export replayed by `wavefit replay` in
# MuJoCo on the robot's own model (the G1's MJCF from the shared data, the H1's URDF). Needs
# build/bin/wavefit and ../shared/data; fits go to build/robot_replay/. Usage: robot_replay.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=build/bin/wavefit
data=../shared/data
out=build/robot_replay
mkdir -p "$out"
clip=$data/c3d/cmu/85_02.c3d
declare -A MODEL=([g1]=$data/mjcf/unitree_g1/g1_mocap_29dof.xml [h1]=configs/robots/unitree_h1/h1.urdf)
for robot in g1 h1; do
  for stage in off auto; do
    dir=$out/${robot}_$stage
    "$bin" fit --flagfile=configs/robots/unitree_$robot/cmu41.flags --markers="$clip" --export=mjlab_npz \
      --robot_stage=$stage --out="$dir" > "$dir.log" 2>&1
    "$bin" replay --mjcf="${MODEL[$robot]}" --motion="$dir/motion.npz" --json="$dir/replay.json" > /dev/null 2>&1
  done
done
/usr/bin/python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
print("| profile | stage | FK mean / worst mm | lowest point median mm (frames > 20 mm) | penetration mm "
      "| slide mean cm | self-penetration mm | joint change RMS deg (legs, waist, arms, all) | CPU stage / first "
      "| joints out of the MJCF's ranges |")
print("|---|---|---|---|---|---|---|---|---|---|")
for robot in ("g1", "h1"):
    for stage in ("off", "auto"):
        d = f"{out}/{robot}_{stage}"
        r = json.load(open(f"{d}/replay.json"))
        rep = json.load(open(f"{d}/report.json"))
        fk, low, pen, slide, sc = r["fk"], r["floor"], r["floor_penetration"], r["slide"], r["self_contacts"]
        s = rep.get("robot_stage")
        change = ", ".join("%.2f" % s["joint_change_rms_deg"][g] for g in ("legs", "waist", "arms", "overall")) if s else ""
        cpu = "%.1f / %.1f s" % (s["cpu_seconds"], s["first_stage_cpu_seconds"]) if s else ""
        slide_cm = "%.2f" % slide["mean_cm"] if slide["contact_frames"] else "no contact"
        print(f"| {robot.upper()} | {'first only' if stage == 'off' else 'with robot stage'} "
              f"| {fk['mean_mm']:.1f} / {fk['max_mm']:.1f} | {low['median_mm']:.1f} ({100 * low['fraction_above']:.1f} %) "
              f"| {pen['max_mm']:.1f} | {slide_cm} | {sc['max_penetration_mm']:.1f} | {change} | {cpu} "
              f"| {len(r['joints_out_of_range'])} |")
PY
