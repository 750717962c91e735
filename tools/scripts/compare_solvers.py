#!/usr/bin/python3
"""Compare solver strategies: run `wavefit fit` over a grid of flags on one or more captures.

Each run writes into its own folder OUT/runs/NNN_CAPTURE/ (fit outputs, which tools/scripts/plot_fit.py
can draw, and the run's stderr); the script reads only the run's report.json (never its log) and
prints one Markdown table with, per run: wall time (measured around the whole `wavefit fit`
process), Ceres iterations, final cost, marker RMS and max marker error (mm), RMS jerk of the
trajectory (rad/s³) and, when the capture has a truth CSV, the joint RMS against it (degrees,
over every joint and frame; rows matched by time, joints = the columns after the six base_*).
The table is also written as OUT/comparison.md and OUT/comparison.csv (plain numbers in the units
of the column names), and OUT/comparison.png plots marker RMS (and joint RMS, with a
truth) against time taken. A run that fails (non-zero exit, time-out, unreadable report) is a
row with its one-line error, never a crash.

Captures (--capture, repeatable, or `capture:` lines in the grid file) are comma-separated
key=value pairs:
    markers=CLIP.c3d|CLIP.trc   (required)
    model=M.urdf                (default configs/models/performer.urdf)
    markerset=S.csv             (default configs/markersets/performer_cmu41.csv)
    truth=truth.csv             (optional: ground truth from `wavefit synth`; adds joint RMS)
    name=NAME                   (optional: label in the table; default the markers file's stem)
    any other key=value         passed to every fit of that capture as --key=value (e.g. end=2)

Grid (--grid=FILE, e.g. configs/compare_default.grid, and/or --set=LINE, repeatable): lines
    FLAG=V1, V2, ...
mean "run with --FLAG=V1, then with --FLAG=V2, ...". A value may carry extra flags bound to it,
separated by spaces: `method=wavelet, bspline --level=3, sequential` runs the B-spline fit at
level 3 only. The lines of one block are crossed (Cartesian product); blocks are separated by
blank lines (or `---`) and the grid is the union of the blocks, so one block can sweep the
methods and another the solvers without crossing them. `#` starts a comment. --set lines form
one block of their own. With no grid at all, the three methods with defaults are run.
Identical runs (same capture and flags) are run once.

Example:
    tools/scripts/compare_solvers.py --out=/tmp/cmp --grid=configs/compare_default.grid \\
        --capture markers=data/cmu_85_02.c3d,end=2,name=cmu_85_02
    tools/scripts/compare_solvers.py --out=/tmp/cmp --set='method=wavelet, sequential' \\
        --set='lambda=1e-12, 1e-10' --capture markers=syn/markers.trc,truth=syn/truth.csv
"""

import argparse
import csv
import json
import math
import os
import shlex
import subprocess
import sys
import time

SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT_MODEL = os.path.join(SOURCE_DIR, "configs", "models", "performer.urdf")
DEFAULT_MARKERSET = os.path.join(SOURCE_DIR, "configs", "markersets", "performer_cmu41.csv")
CAPTURE_KEYS = ("markers", "model", "markerset", "truth", "name")

COLUMNS = [
    ("run", "#"),
    ("capture", "capture"),
    ("flags", "flags"),
    ("status", "status"),
    ("wall_s", "wall s"),
    ("iterations", "Ceres iterations"),
    ("final_cost", "final cost"),
    ("marker_rms_mm", "marker RMS mm"),
    ("max_error_mm", "max marker error mm"),
    ("rms_jerk_rad_s3", "RMS jerk rad/s³"),
    ("joint_rms_deg", "joint RMS deg"),
    ("error", "error"),
]


class GridError(Exception):
    pass


def parse_capture(text):
    """'markers=a.trc,truth=t.csv,end=2' -> dict with capture keys and extra fit flags."""
    capture = {"model": DEFAULT_MODEL, "markerset": DEFAULT_MARKERSET, "truth": None, "flags": []}
    for item in [s.strip() for s in text.split(",") if s.strip()]:
        if "=" not in item:
            raise GridError("capture '%s': expected key=value, got '%s'" % (text, item))
        key, value = [s.strip() for s in item.split("=", 1)]
        key = key.lstrip("-")
        if key in CAPTURE_KEYS:
            capture[key] = value
        else:
            capture["flags"].append("--%s=%s" % (key, value))
    if not capture.get("markers"):
        raise GridError("capture '%s': markers=FILE is required" % text)
    if not capture.get("name"):
        capture["name"] = os.path.splitext(os.path.basename(capture["markers"]))[0]
    return capture


def parse_grid_line(line, where):
    """'method=wavelet, bspline --level=3' -> [['--method=wavelet'], ['--method=bspline', '--level=3']]."""
    if "=" not in line:
        raise GridError("%s: expected FLAG=V1, V2, ..., got '%s'" % (where, line))
    flag, values = line.split("=", 1)
    flag = flag.strip().lstrip("-")
    if not flag or " " in flag:
        raise GridError("%s: bad flag name '%s'" % (where, flag))
    options = []
    for value in values.split(","):
        words = shlex.split(value)
        if not words:
            raise GridError("%s: empty value in '%s'" % (where, line))
        extra = words[1:]
        for word in extra:
            if not word.startswith("--"):
                raise GridError("%s: extra flag '%s' must look like --name=value" % (where, word))
        options.append(["--%s=%s" % (flag, words[0])] + extra)
    return options


def read_grid_file(path, captures):
    """Blocks of grid lines; `capture:` lines are appended to captures."""
    blocks, block = [], []
    with open(path) as f:
        for number, raw in enumerate(f, 1):
            line = raw.split("#", 1)[0].strip()
            where = "%s:%d" % (path, number)
            if not line or line == "---":
                if block:
                    blocks.append(block)
                block = []
                continue
            if line.startswith("capture:"):
                try:
                    captures.append(parse_capture(line[len("capture:"):]))
                except GridError as e:
                    raise GridError("%s: %s" % (where, e))
                continue
            block.append(parse_grid_line(line, where))
    if block:
        blocks.append(block)
    return blocks


def expand(blocks):
    """Union over blocks of the product of each block's lines; list of flag lists, unique."""
    runs, seen = [], set()
    for block in blocks:
        combos = [[]]
        for options in block:
            combos = [c + o for c in combos for o in options]
        for combo in combos:
            key = tuple(combo)
            if key not in seen:
                seen.add(key)
                runs.append(combo)
    return runs


def read_table(path):
    """CSV with a header row -> (header list, rows as float lists)."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = [h.strip() for h in next(reader)]
        rows = [[float(x) for x in row] for row in reader if row]
    return header, rows


def joint_rms_deg(trajectory_csv, truth_csv):
    """RMS over matched frames and joints (columns after time and the six base_*), degrees.

    Rows are matched by time (nearest truth row within 1e-4 s); joints by column name.
    """
    t_header, t_rows = read_table(trajectory_csv)
    g_header, g_rows = read_table(truth_csv)
    joints = [name for name in t_header[7:] if name in g_header]
    if not joints:
        raise ValueError("no joint columns shared by %s and %s" % (trajectory_csv, truth_csv))
    t_cols = [t_header.index(n) for n in joints]
    g_cols = [g_header.index(n) for n in joints]
    truth_by_time = sorted((row[0], row) for row in g_rows)
    times = [t for t, _ in truth_by_time]
    import bisect
    total, count = 0.0, 0
    for row in t_rows:
        i = bisect.bisect_left(times, row[0])
        best = None
        for k in (i - 1, i):
            if 0 <= k < len(times) and abs(times[k] - row[0]) < 1e-4:
                best = truth_by_time[k][1]
        if best is None:
            continue
        for a, b in zip(t_cols, g_cols):
            total += (row[a] - best[b]) ** 2
            count += 1
    if count == 0:
        raise ValueError("no trajectory rows match the truth's times")
    return math.degrees(math.sqrt(total / count))


def one_line_error(stderr, returncode):
    lines = [l.strip() for l in stderr.splitlines() if l.strip()]
    for line in reversed(lines):
        if "error" in line.lower():
            return line
    if lines:
        return lines[-1]
    return "exit status %d" % returncode


def run_one(wavefit, capture, flags, common, run_dir, timeout):
    row = {"capture": capture["name"], "flags": " ".join(flags) or "(defaults)"}
    command = [wavefit, "fit", "--markers=" + capture["markers"], "--model=" + capture["model"],
               "--markerset=" + capture["markerset"], "--out=" + run_dir]
    command += common + capture["flags"] + flags
    os.makedirs(run_dir, exist_ok=True)
    start = time.monotonic()
    try:
        proc = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              universal_newlines=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        row.update(status="failed", wall_s=time.monotonic() - start,
                   error="timed out after %g s" % timeout)
        return row
    except OSError as e:
        row.update(status="failed", wall_s=0.0, error="cannot run %s: %s" % (wavefit, e))
        return row
    row["wall_s"] = time.monotonic() - start
    with open(os.path.join(run_dir, "stderr.txt"), "w") as f:
        f.write(proc.stderr)
    if proc.returncode != 0:
        row.update(status="failed", error=one_line_error(proc.stderr, proc.returncode))
        return row
    try:
        with open(os.path.join(run_dir, "report.json")) as f:
            report = json.load(f)
        row.update(status="ok",
                   iterations=int(report["iterations"]),
                   final_cost=float(report["final_cost"]),
                   marker_rms_mm=1e3 * float(report["marker_rms_m"]),
                   max_error_mm=1e3 * float(report["max_error_m"]),
                   rms_jerk_rad_s3=float(report["rms_jerk_rad_s3"]),
                   method=report.get("method", ""))
    except (OSError, ValueError, KeyError, TypeError) as e:
        row.update(status="failed", error="report.json: %s" % e)
        return row
    if capture.get("truth"):
        try:
            row["joint_rms_deg"] = joint_rms_deg(os.path.join(run_dir, "trajectory.csv"),
                                                 capture["truth"])
        except (OSError, ValueError, StopIteration, IndexError) as e:
            row["error"] = "joint RMS: %s" % e
    return row


def format_cell(key, value):
    if value is None or value == "":
        return ""
    if isinstance(value, float):
        if key == "final_cost":
            return "%.4g" % value
        if key == "wall_s":
            return "%.2f" % value
        if key == "rms_jerk_rad_s3":
            return "%.4g" % value
        return "%.3f" % value if abs(value) < 10 else "%.2f" % value
    return str(value)


def markdown_table(rows, has_truth):
    columns = [c for c in COLUMNS if has_truth or c[0] != "joint_rms_deg"]
    if not any(r.get("error") for r in rows):
        columns = [c for c in columns if c[0] != "error"]
    lines = ["| " + " | ".join(title for _, title in columns) + " |",
             "|" + "|".join("---" if k in ("capture", "flags", "status", "error") else "---:"
                            for k, _ in columns) + "|"]
    for row in rows:
        cells = [format_cell(k, row.get(k)).replace("|", "\\|") for k, _ in columns]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def write_csv(rows, path):
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow([k for k, _ in COLUMNS])
        for row in rows:
            writer.writerow(["%.9g" % row[k] if isinstance(row.get(k), float) else row.get(k, "")
                             for k, _ in COLUMNS])


def plot(rows, path):
    """Marker RMS (and joint RMS when known) against wall time; colour = method, shape = capture."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ok = [r for r in rows if r.get("status") == "ok"]
    with_truth = [r for r in ok if r.get("joint_rms_deg") is not None]
    panels = [("marker_rms_mm", "marker RMS (mm)", ok)]
    if with_truth:
        panels.append(("joint_rms_deg", "joint RMS against the truth (deg)", with_truth))
    fig, axes = plt.subplots(1, len(panels), figsize=(7.5 * len(panels), 5.5), dpi=120,
                             squeeze=False)
    colours = {"wavelet": "tab:red", "bspline": "tab:blue", "sequential": "tab:gray"}
    shapes = ["o", "s", "^", "D", "v", "P", "X"]
    captures = list(dict.fromkeys(r["capture"] for r in rows))
    for ax, (key, label, subset) in zip(axes[0], panels):
        for ci, name in enumerate(captures):
            for method, colour in colours.items():
                pts = [r for r in subset if r["capture"] == name and r.get("method") == method]
                if not pts:
                    continue
                legend = method if len(captures) == 1 else "%s, %s" % (name, method)
                ax.scatter([max(r["wall_s"], 1e-3) for r in pts], [r[key] for r in pts],
                           marker=shapes[ci % len(shapes)], s=50, color=colour, alpha=0.8,
                           edgecolors="black", linewidths=0.5, label=legend)
        for r in subset:
            ax.annotate(str(r["run"]), (max(r["wall_s"], 1e-3), r[key]),
                        textcoords="offset points", xytext=(4, 3), fontsize=7)
        ax.set_xscale("log")
        ax.set_xlabel("wall time per fit (s, log scale)")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
        if subset:
            ax.legend(fontsize=8, loc="best")
    failed = len(rows) - len(ok)
    title = "wavefit fit strategies: accuracy against time taken (numbers: table rows)"
    if failed:
        title += "; %d failed run%s not shown" % (failed, "s" if failed > 1 else "")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True, help="folder for the runs and the table")
    parser.add_argument("--capture", action="append", default=[], metavar="KEY=V,...",
                        help="a capture: markers=FILE[,model=,markerset=,truth=,name=,FLAG=V...]")
    parser.add_argument("--grid", action="append", default=[], metavar="FILE",
                        help="grid file (see above); repeatable")
    parser.add_argument("--set", action="append", default=[], metavar="FLAG=V1,V2",
                        help="one grid line; the --set lines form one block")
    parser.add_argument("--flags", default="",
                        help="extra flags for every run, e.g. '--flagfile=configs/fast.flags'")
    parser.add_argument("--wavefit", default=os.path.join(SOURCE_DIR, "build", "bin", "wavefit"),
                        help="the wavefit program (default: build/bin/wavefit of this tree)")
    parser.add_argument("--timeout", type=float, default=600, help="seconds per run (default 600)")
    parser.add_argument("--dry-run", action="store_true", help="print the runs, run nothing")
    args = parser.parse_args(argv)

    captures, blocks = [], []
    try:
        for text in args.capture:
            captures.append(parse_capture(text))
        for path in args.grid:
            blocks += read_grid_file(path, captures)
        if args.set:
            blocks.append([parse_grid_line(line, "--set") for line in args.set])
    except (GridError, OSError) as e:
        print("compare_solvers: error: %s" % e, file=sys.stderr)
        return 2
    if not captures:
        print("compare_solvers: error: no capture (--capture markers=FILE,...)", file=sys.stderr)
        return 2
    if not blocks:
        blocks = [[parse_grid_line("method=wavelet, bspline --level=5, sequential", "default")]]
    runs = expand(blocks)
    common = shlex.split(args.flags)
    has_truth = any(c.get("truth") for c in captures)

    if args.dry_run:
        for capture in captures:
            for flags in runs:
                print(capture["name"], " ".join(common + capture["flags"] + flags))
        return 0

    os.makedirs(args.out, exist_ok=True)
    rows = []
    total = len(captures) * len(runs)
    for capture in captures:
        for flags in runs:
            n = len(rows) + 1
            run_dir = os.path.join(args.out, "runs", "%03d_%s" % (n, capture["name"]))
            print("[%d/%d] %s %s" % (n, total, capture["name"], " ".join(flags)),
                  file=sys.stderr, flush=True)
            rows.append(run_one(args.wavefit, capture, flags, common, run_dir, args.timeout))
            rows[-1]["run"] = n

    table = markdown_table(rows, has_truth)
    print(table)
    written = [os.path.join(args.out, "comparison.md"), os.path.join(args.out, "comparison.csv"),
               os.path.join(args.out, "comparison.png")]
    with open(written[0], "w") as f:
        f.write(table + "\n")
    write_csv(rows, written[1])
    try:
        plot(rows, written[2])
    except Exception as e:  # A plotting problem must not lose the table.
        print("compare_solvers: warning: plot not written: %s" % e, file=sys.stderr)
        written.pop()
    print("\nwritten: " + ", ".join(written))
    return 0


if __name__ == "__main__":
    sys.exit(main())
