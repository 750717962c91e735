#!/usr/bin/python3
"""Prints the Markdown tables of tools/bench/bench.sh from the Google Benchmark JSON files in DIR.

    tools/bench/bench_table.py build/bench

micro_*.json: one row per benchmark (time per item, CPU). fit_*.json: one row per whole fit,
then the batch / sequential ratios measured in the same run, and each method's cost per frame
relative to its 5 s clip at the same rate.
"""
import glob
import json
import os
import platform
import sys


def load(pattern):
    rows, context = [], {}
    for path in sorted(glob.glob(pattern)):
        try:
            with open(path) as f:
                data = json.load(f)
        except (OSError, ValueError) as e:
            print("bench_table.py: %s: skipped, not readable JSON (%s)" % (path, e), file=sys.stderr)
            continue
        context = data.get("context", context)
        rows.extend(b for b in data.get("benchmarks", []) if b.get("run_type", "iteration") == "iteration")
    return rows, context


def seconds(b, key):
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b.get("time_unit", "ns")]
    return b[key] * scale


def machine(context):
    cpu = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return "%s, %s cores (%s MHz), %s (wavefit Release; Google Benchmark library: %s build)" % (
        cpu, context.get("num_cpus", os.cpu_count()), context.get("mhz_per_cpu", "?"),
        platform.platform(terse=True), context.get("library_build_type", "?"))


def main(argv):
    if len(argv) != 2 or not os.path.isdir(argv[1]):
        print("usage: bench_table.py DIR", file=sys.stderr)
        return 2
    directory = argv[1]
    micro, context = load(os.path.join(directory, "micro_*.json"))
    fits, fit_context = load(os.path.join(directory, "fit_*.json"))
    context = context or fit_context
    print("Machine: %s; load average at start %s.\n" % (machine(context), context.get("load_avg", "?")))
    if micro:
        print("| micro-benchmark | CPU per item | nonzero functions |")
        print("|---|---:|---:|")
        for b in micro:
            nonzero = b.get("nonzero")
            print("| %s | %.0f ns | %s |" % (b["name"], seconds(b, "cpu_time") * 1e9,
                                           "%.0f" % nonzero if nonzero is not None else ""))
        print()
    if not fits:
        return 0
    print("| fit | frames | wall s | CPU s | frames/s (CPU) | peak MB | kB/frame | joint RMS ° | marker RMS mm | RMS jerk rad/s³ | rounds |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    by_name = {}
    for b in fits:
        name = b["name"].split("/iterations")[0]
        if b.get("error_occurred"):
            print("| %s | failed: %s |||||||||" % (name, b.get("error_message", "")))
            continue
        by_name[name] = b
        cpu = seconds(b, "cpu_time")
        print("| %s | %d | %.2f | %.2f | %.0f | %.0f | %.1f | %.2f | %.2f | %.0f | %d |" % (
            name, b["frames"], seconds(b, "real_time"), cpu, b["frames"] / cpu, b["peak_rss_mb"],
            b["peak_rss_mb"] * 1024 / b["frames"], b["joint_rms_deg"], b["marker_rms_mm"], b["rms_jerk"],
            b["rounds"]))
    print()
    ratios = []
    for name, b in sorted(by_name.items()):
        parts = name.split("/")
        if parts[1] == "sequential":
            continue
        sequential = by_name.get("/".join([parts[0], "sequential"] + parts[2:]))
        if sequential:
            ratios.append("| %s vs sequential, %s %s | %.1f× | %.2f× | %.3f× |" % (
                parts[1], parts[2], parts[3], seconds(b, "cpu_time") / seconds(sequential, "cpu_time"),
                b["joint_rms_deg"] / sequential["joint_rms_deg"], b["rms_jerk"] / sequential["rms_jerk"]))
    if ratios:
        print("| same run | time ratio (CPU) | joint-error ratio | jerk ratio |")
        print("|---|---:|---:|---:|")
        print("\n".join(ratios))
        print()
    flat = []
    for name, b in sorted(by_name.items()):
        parts = name.split("/")
        if parts[2] == "5s":
            continue
        short = by_name.get("/".join(parts[:2] + ["5s", parts[3]]))
        if short:
            per_frame = seconds(b, "cpu_time") / b["frames"]
            short_per_frame = seconds(short, "cpu_time") / short["frames"]
            flat.append("| %s | %.2f ms | %.2f ms | %.2f× |" % (
                name, per_frame * 1e3, short_per_frame * 1e3, per_frame / short_per_frame))
    if flat:
        print("| cost per frame | this clip | 5 s clip | ratio |")
        print("|---|---:|---:|---:|")
        print("\n".join(flat))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
