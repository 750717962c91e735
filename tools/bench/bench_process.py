#!/usr/bin/env python3
"""Whole-process benchmark of `wavefit fit`: what a user waits for, file in to files out.

Synthesises the clips of the speed targets (the shipped performer, 38 DOF, 41 CMU markers;
60 Hz, 1 mm noise, about 10 % of samples occluded, one fast movement per 5 s, seed 21), fits
each with every binary given, under /usr/bin/time, and prints one Markdown table: wall and CPU
seconds, frames per wall and per CPU second, peak memory, joint RMS against the truth and
marker RMS. Cases run interleaved (binary A, binary B, A, B, ...) so that load from other jobs
falls on all of them alike, and each figure is the median of --repeats runs; compare the
ratios in one table, not times across tables.

    tools/bench/bench_process.py                          build/bin/wavefit, 5 and 60 s clips
    tools/bench/bench_process.py --baseline=OTHER/wavefit    a column pair per binary: the change vs the last
    tools/bench/bench_process.py --seconds=5 --repeats=3 --case='threads2=--num_threads=2'

Called by `tools/bench/bench.sh --process`.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools", "scripts"))
from compare_solvers import joint_rms_deg  # noqa: E402

MODEL = ["--model=" + os.path.join(ROOT, "configs/models/performer.urdf"),
         "--markerset=" + os.path.join(ROOT, "configs/markersets/performer_cmu41.csv")]
DEFAULT_CASES = ["default=", "threads2=--num_threads=2", "sequential=--method=sequential"]


def synthesize(binary, seconds, out):
    if os.path.exists(os.path.join(out, "markers.trc")):
        return
    subprocess.run([binary, "synth"] + MODEL +
                   ["--duration=%g" % seconds, "--noise_mm=1", "--occlusion_rate=0.5", "--seed=21",
                    "--fast_movements=%d" % max(1, int(seconds / 5)), "--out=" + out],
                   check=True, stdout=subprocess.DEVNULL)


def run_fit(binary, clip, flags, out):
    timing = out + ".time"
    command = ["/usr/bin/time", "-f", "%e %U %S %M", "-o", timing, binary, "fit",
               "--markers=" + os.path.join(clip, "markers.trc"), "--out=" + out] + MODEL + flags
    done = subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        raise RuntimeError("%s failed: %s" % (" ".join(command), done.stderr.strip().splitlines()[-1:]))
    wall, user, system, rss_kb = open(timing).read().split()[-4:]
    report = json.load(open(os.path.join(out, "report.json")))
    return {
        "wall": float(wall),
        "cpu": float(user) + float(system),
        "rss_mb": int(rss_kb) / 1024.0,
        "joint_deg": joint_rms_deg(os.path.join(out, "trajectory.csv"), os.path.join(clip, "truth.csv")),
        "marker_mm": report["marker_rms_m"] * 1e3,
        "iterations": report.get("iterations"),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--binary", default=os.path.join(ROOT, "build/bin/wavefit"))
    parser.add_argument("--baseline", help="another wavefit binary, e.g. a build of the last commit")
    parser.add_argument("--seconds", default="5,60", help="clip lengths, comma-separated")
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--case", action="append", help="NAME=FLAGS (space-separated); default: %s" %
                        ", ".join(DEFAULT_CASES))
    parser.add_argument("--work", default=os.path.join(tempfile.gettempdir(), "wavefit_bench_process"))
    args = parser.parse_args()
    binaries = [("this", args.binary)] + ([("baseline", args.baseline)] if args.baseline else [])
    for _, binary in binaries:
        if not os.access(binary, os.X_OK):
            sys.exit("bench_process: %s is not an executable (build first)" % binary)
    cases = []
    for spec in args.case or DEFAULT_CASES:
        name, _, flags = spec.partition("=")
        cases.append((name, flags.split()))
    rows = []
    for seconds in [float(s) for s in args.seconds.split(",")]:
        clip = os.path.join(args.work, "clip_%gs" % seconds)
        synthesize(args.binary, seconds, clip)
        frames = sum(1 for line in open(os.path.join(clip, "truth.csv")) if line[:1].isdigit() or line[:1] == "-")
        samples = {}
        for repeat in range(args.repeats):
            for name, flags in cases:
                for label, binary in binaries:
                    out = os.path.join(args.work, "fit_%gs_%s_%s" % (seconds, name, label))
                    print("bench_process: %gs %s %s (%d/%d)" % (seconds, name, label, repeat + 1, args.repeats),
                          file=sys.stderr)
                    samples.setdefault((name, label), []).append(run_fit(binary, clip, flags, out))
        for name, flags in cases:
            for label, _ in binaries:
                runs = samples[(name, label)]
                median = {key: statistics.median(r[key] for r in runs) for key in ("wall", "cpu", "rss_mb")}
                last = runs[-1]
                rows.append((seconds, frames, name, " ".join(flags), label, median, last))
    print("| clip | frames | case | flags | binary | wall s | CPU s | frames / wall s | frames / CPU s "
          "| peak MB | Ceres iterations | joint RMS ° | marker RMS mm |")
    print("|---|---:|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for seconds, frames, name, flags, label, median, last in rows:
        print("| %g s | %d | %s | %s | %s | %.2f | %.2f | %.0f | %.0f | %.0f | %s | %.3f | %.2f |" %
              (seconds, frames, name, flags or "(defaults)", label, median["wall"], median["cpu"],
               frames / median["wall"], frames / median["cpu"], median["rss_mb"], last["iterations"],
               last["joint_deg"], last["marker_mm"]))


if __name__ == "__main__":
    main()
