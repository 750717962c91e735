#!/usr/bin/python3
"""PNG figures like Ude, Atkeson & Riley (2000) from `wavefit fit` output folders.

    tools/scripts/plot_fit.py --out=FIGS DIR [DIR ...] [--dof=NAME] [--basis=samples.csv] [--jacobian=J.txt]

Each DIR is a `wavefit fit --out` folder (report.json, trajectory.csv, coefficients.json); give
the fits of one capture by different methods, e.g. sequential, `bspline --level=3` (the coarse
fit) and wavelet. Written into --out (the list is printed):

  fig5_<dof>.png          one coordinate over time (--dof, default the first joint), one curve
                          per DIR labelled by its method. Shaded: frames where at least one
                          marker that depends on that DOF was not measured. The dependent
                          markers are those on links of the subtree below the DOF's joint in the
                          model's URDF (every marker for the base_* coordinates); the gaps are
                          read from the first DIR's markers file (a .trc directly; a .c3d is
                          converted with `wavefit markers`; without it no shading is drawn).
                          With --truth=truth.csv (`wavefit synth`) the truth is drawn dotted.
                          A DIR with trajectory_std.csv (`fit --uncertainty`) gets a +-2 sigma
                          band around its curve.
  fig6_marker_error.png   the paper's average marker error per frame (report.json
                          per_frame_error_m, mm) over time, one curve per DIR.
  active_wavelets_<n>.png per DIR with wavelets: per-frame marker RMS with the refinement
                          tolerance above, and below one row per level with a box for every
                          active wavelet, spanning [c - 1/2^(j+1), c + 1/2^(j+1)] around its
                          approximate support centre c = (i + 0.5) / 2^j (normalised time),
                          shaded by its largest coefficient magnitude.
  per_marker_rms.png      marker RMS per marker, one bar per DIR.
  lambda_selection_<n>.png per DIR fitted with `--lambda=auto`: the criterion over the lambda
                          grid of each window, the chosen lambda marked.
  self_check_<n>.png      per DIR fitted with `--self_check=N`: the fill error of each hidden
                          span against its length, batch fit and per-frame IK.
  data_quality_<n>.png    per DIR whose report.json has a data_quality section: above, a
                          timeline per marker of its dropouts (grey), label swaps (orange, both
                          markers) and outliers (red ticks); below, per DOF the intervals the
                          data did not determine and the prior bridged (blue: no visible marker
                          depends on the DOF; light blue: the marker Jacobian is rank-deficient
                          in it). Only markers and DOFs with events get a row.
  fig2_basis.png          with --basis=CSV (`wavefit basis --degree=3 --level=3 --samples=401`):
                          a B-spline and a wavelet of that level.
  fig3_jacobian.png,      with --jacobian=FILE (`wavefit fit --dump_jacobian=FILE`): the
  fig4_jtj.png            sparsity of J and of JᵀJ (J includes the prior's rows, so JᵀJ is the
                          paper's JᵀJ + λΩ). Entries are shown where the stored value is
                          non-zero (--structural: every stored entry); large matrices are binned
                          to at most --max_pixels per side, a pixel is dark if any entry in it is.
"""

import argparse
import math
import os
import sys

import matplotlib
import matplotlib.patches

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fit_folder import (  # noqa: E402
    SOURCE_DIR, Fit, dependent_markers, marker_visibility, read_csv_table, unique_labels)

STYLES = {"sequential": dict(color="tab:gray", lw=1.0),
          "bspline": dict(color="tab:blue", lw=1.4, ls="--"),
          "wavelet": dict(color="tab:red", lw=1.6)}
DPI = 120


def style(fit, fits):
    """The paper's look: sequential grey, coarse B-splines dashed blue, wavelets red; a method
    given twice falls back to matplotlib's colour cycle."""
    if sum(f.method == fit.method for f in fits) > 1:
        return dict(lw=1.3)
    return dict(STYLES.get(fit.method, dict(lw=1.3)))


def intervals(mask):
    """[(begin, end)] index runs where mask is true (end exclusive)."""
    runs, begin = [], None
    for k, value in enumerate(mask):
        if value and begin is None:
            begin = k
        elif not value and begin is not None:
            runs.append((begin, k))
            begin = None
    if begin is not None:
        runs.append((begin, len(mask)))
    return runs


def save(fig, out, name, written):
    path = os.path.join(out, name)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    written.append(path)


def fig5(fits, dof, out, wavefit, written, notes, truth=None):
    header = fits[0].header
    if dof is None:
        dof = header[7] if len(header) > 7 else header[1]
    if dof not in header:
        raise SystemExit("plot_fit: error: --dof=%s is not a column of %s/trajectory.csv (%s ...)"
                         % (dof, fits[0].path, ", ".join(header[1:10])))
    linear = dof in ("base_x", "base_y", "base_z")
    scale, unit = (1.0, "m") if linear else (180.0 / math.pi, "deg")
    fig, ax = plt.subplots(figsize=(12, 4.5))
    t_all = []
    for fit in fits:
        if dof not in fit.header:
            notes.append("%s has no column %s" % (fit.path, dof))
            continue
        t = fit.data[:, 0]
        t_all.append(t)
        column = fit.header.index(dof)
        lines = ax.plot(t, scale * fit.data[:, column], label=fit.label, **style(fit, fits))
        if fit.std is not None and fit.std.shape == fit.data.shape:
            q, sigma = scale * fit.data[:, column], scale * fit.std[:, column]
            ax.fill_between(t, q - 2 * sigma, q + 2 * sigma, color=lines[0].get_color(), alpha=0.2,
                            lw=0, label="%s ±2σ" % fit.label)
    if truth:
        t_header, t_data = read_csv_table(truth)
        if dof in t_header:
            ax.plot(t_data[:, 0], scale * t_data[:, t_header.index(dof)], color="black", lw=0.8,
                    ls=":", label="truth", zorder=5)
        else:
            notes.append("fig5: %s has no column %s" % (truth, dof))
    markers = dependent_markers(fits[0], dof)
    (vis, reason) = marker_visibility(fits[0], wavefit) if markers else (None, "no model/markerset")
    if vis is not None and t_all:
        times, visible = vis
        t0, t1 = min(t[0] for t in t_all), max(t[-1] for t in t_all)
        used = [m for m in markers if m in visible]
        if used:
            missing = ~np.all(np.array([visible[m] for m in used]), axis=0)
            dt = np.median(np.diff(times)) if len(times) > 1 else 0
            first = True
            for b, e in intervals(missing):
                lo, hi = times[b] - dt / 2, times[e - 1] + dt / 2
                if hi < t0 or lo > t1:
                    continue
                ax.axvspan(max(lo, t0), min(hi, t1), color="gold", alpha=0.35, lw=0,
                           label=("a marker depending on %s missing (%d markers)" %
                                  (dof, len(used))) if first else None)
                first = False
            if first:
                ax.plot([], [], " ", label="no gap in the %d markers depending on %s"
                        % (len(used), dof))
        else:
            notes.append("fig5: none of the markers of %s found in the markers file" % dof)
    elif reason:
        notes.append("fig5: no gap shading: %s" % reason)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("%s (%s)" % (dof, unit))
    ax.set_title("Fig. 5: %s over time" % dof)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    save(fig, out, "fig5_%s.png" % dof, written)


def fig6(fits, out, written):
    fig, ax = plt.subplots(figsize=(12, 4.5))
    for fit in fits:
        e = np.array([np.nan if x is None else x for x in fit.report["per_frame_error_m"]], float)
        ax.plot(fit.frame_times(e), 1e3 * e, label="%s (RMS %.2f mm)" %
                (fit.label, 1e3 * fit.report["marker_rms_m"]), **style(fit, fits))
    ax.set_xlabel("time (s)")
    ax.set_ylabel("average marker error per frame (mm)\n√(Σ|error|²) / visible markers")
    ax.set_title("Fig. 6: marker error per frame")
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    save(fig, out, "fig6_marker_error.png", written)


def active_wavelets(fit, index, out, written):
    c = fit.coefficients
    if not c or c.get("representation") != "multiresolution":
        return
    functions = c.get("functions", [])
    wavelets = [f for f in functions if f.get("type") == "wavelet"]
    if fit.method != "wavelet" and not wavelets:
        return
    coarse, top = int(c["coarse_level"]), int(c["max_level"])
    start, duration = float(c["start_time_s"]), float(c["duration_s"])
    fig, (ax_e, ax_w) = plt.subplots(2, 1, figsize=(9, 6), sharex=True,
                                     gridspec_kw=dict(height_ratios=[1, 1.6]))
    rms = np.array([np.nan if x is None else x for x in fit.report["per_frame_rms_m"]], float)
    ax_e.plot(fit.frame_times(rms), 1e3 * rms, color="tab:red", lw=1.2, label="final fit")
    if fit.report.get("tolerance_m"):
        ax_e.axhline(1e3 * fit.report["tolerance_m"], color="black", ls=":", lw=1,
                     label="refinement tolerance")
    ax_e.set_ylabel("marker RMS\nper frame (mm)")
    ax_e.set_ylim(bottom=0)
    ax_e.grid(True, alpha=0.3)
    ax_e.legend(fontsize=8, loc="lower right")
    magnitudes = [max(abs(x) for x in f["coefficients"]) for f in wavelets] or [1.0]
    vmax = max(magnitudes) or 1.0
    cmap = plt.get_cmap("Blues")
    for f, magnitude in zip(wavelets, magnitudes):
        j, i = int(f["level"]), int(f["index"])
        centre = (i + 0.5) / 2.0 ** j
        half = 0.5 / 2.0 ** j
        ax_w.add_patch(matplotlib.patches.Rectangle(
            (start + duration * (centre - 0.9 * half), j - 0.4), duration * 1.8 * half, 0.8,
            facecolor=cmap(0.3 + 0.7 * min(1.0, magnitude / vmax)), edgecolor="navy", lw=0.5))
    ax_w.set_ylim(top - 0.5, coarse - 0.5)
    ax_w.set_yticks(range(coarse, top))
    ax_w.set_xlim(start, start + duration)
    ax_w.set_xlabel("time (s)")
    ax_w.set_ylabel("wavelet level j")
    per_level = {}
    for f in wavelets:
        per_level[int(f["level"])] = per_level.get(int(f["level"]), 0) + 1
    ax_w.set_title("active wavelets: %d (%s) on %d B-splines of level %d; darker = larger coefficient"
                   % (len(wavelets), ", ".join("j=%d: %d" % kv for kv in sorted(per_level.items()))
                      or "none", len(functions) - len(wavelets), coarse), fontsize=9)
    ax_w.grid(True, axis="x", alpha=0.3)
    fig.suptitle("Where the adaptive loop put resolution (%s)" % fit.label, fontsize=11)
    save(fig, out, "active_wavelets_%d.png" % index, written)


def per_marker(fits, out, written):
    names = list(fits[0].report["per_marker_rms_m"].keys())
    width = 0.8 / len(fits)
    fig, ax = plt.subplots(figsize=(min(14, max(9, 0.25 * len(names))), 4.5))
    x = np.arange(len(names))
    for k, fit in enumerate(fits):
        values = fit.report["per_marker_rms_m"]
        y = [1e3 * values[n] if values.get(n) is not None else np.nan for n in names]
        colour = style(fit, fits).get("color")
        ax.bar(x - 0.4 + width * (k + 0.5), y, width, label=fit.label, color=colour)
    ax.set_xticks(x)
    ax.set_xticklabels(names, rotation=90, fontsize=7)
    ax.set_xlim(-0.6, len(names) - 0.4)
    ax.set_ylabel("marker RMS (mm)")
    ax.set_xlabel("marker")
    ax.set_title("Marker RMS per marker")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, out, "per_marker_rms.png", written)


def lambda_selection(fit, index, out, written):
    selection = fit.report.get("lambda_selection")
    if not selection:
        return
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for w, window in enumerate(selection["windows"]):
        lambdas = np.array(window["lambdas"], float)
        criterion = np.array(window["criterion_m2"], float)
        lines = ax.loglog(lambdas, criterion, "o-", ms=3,
                          label="%.1f-%.1f s: λ = %.3g" % (window["start_time_s"], window["end_time_s"],
                                                         window["lambda"]))
        ax.axvline(window["lambda"], color=lines[0].get_color(), ls="--", lw=0.8)
    ax.axvline(1e-11, color="grey", ls=":", lw=0.8, label="default λ = 1e-11")
    ax.set_xlabel("λ (per frame, physical time)")
    ax.set_ylabel("criterion (m²): %s" % selection.get("method", "?"))
    ax.set_title("λ selection: %s" % fit.label)
    ax.grid(True, alpha=0.3, which="both")
    ax.legend(fontsize=8)
    save(fig, out, "lambda_selection_%d.png" % index, written)


def self_check(fit, index, out, written):
    check = fit.report.get("self_check")
    if not check:
        return
    fig, ax = plt.subplots(figsize=(8, 4.5))
    spans = check["spans"]
    for kind, marker in (("marker", "o"), ("limb", "s")):
        chosen = [s for s in spans if s["kind"] == kind]
        if not chosen:
            continue
        length = [s["seconds"] for s in chosen]
        ax.scatter(length, [1e3 * s["fit_rms_m"] for s in chosen], marker=marker, color="tab:blue",
                   label="%s (%s spans)" % (fit.label, kind))
        ax.scatter(length, [1e3 * s["ik_rms_m"] for s in chosen], marker=marker, color="tab:red",
                   facecolors="none", label="per-frame IK (%s spans)" % kind)
    ax.set_xlabel("hidden span length (s)")
    ax.set_ylabel("fill error RMS (mm)")
    ax.set_title("Self-check: overall %.1f mm (batch) vs %.1f mm (per-frame IK), %d samples"
                 % (1e3 * check["fit_rms_m"], 1e3 * check["ik_rms_m"], check["samples"]))
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, out, "self_check_%d.png" % index, written)
def data_quality(fit, index, out, written):
    quality = fit.report.get("data_quality")
    if not quality:
        return
    start = float(fit.report.get("start_time_s", 0.0))
    end = start + float(fit.report.get("duration_s", 0.0))
    frame = 1.0 / float(fit.report["frame_rate_hz"])
    events = {}
    for d in quality["dropouts"]:
        events.setdefault(d["marker"], []).append(("dropout", d["start_time_s"], d["end_time_s"] + frame))
    for s in quality["swaps"]:
        for name in s["markers"]:
            events.setdefault(name, []).append(("swap", s["start_time_s"], s["end_time_s"] + frame))
    for o in quality["outliers"]:
        events.setdefault(o["marker"], []).append(("outlier", o["time_s"], o["time_s"] + frame))
    bridged = {}
    for b in quality["bridged"]:
        kind = "unobserved" if b["unobserved_frames"] > 0 else "rank"
        bridged.setdefault(b["dof"], []).append((kind, b["start_time_s"], b["end_time_s"] + frame))
    markers, dofs = sorted(events), sorted(bridged)
    rows = max(1, len(markers)) + max(1, len(dofs))
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(11, max(4.0, min(16, 2 + 0.18 * rows))), sharex=True,
                                      gridspec_kw={"height_ratios": [max(1, len(markers)), max(1, len(dofs))]})
    colours = {"dropout": "0.6", "swap": "tab:orange", "outlier": "tab:red", "unobserved": "tab:blue",
               "rank": "lightsteelblue"}
    for ax, names, table in ((top, markers, events), (bottom, dofs, bridged)):
        for row, name in enumerate(names):
            for kind, t0, t1 in table[name]:
                width = max(t1 - t0, 2 * frame)
                ax.broken_barh([(t0, width)], (row - 0.4, 0.8), color=colours[kind], lw=0)
        ax.set_yticks(range(len(names)))
        ax.set_yticklabels(names, fontsize=6)
        ax.set_ylim(-0.6, max(1, len(names)) - 0.4)
        ax.invert_yaxis()
        ax.grid(True, axis="x", alpha=0.3)
    counts = quality.get("counts", {})
    top.set_title("%s: %d outliers, %d label swaps, %d dropouts (%d over the whole clip)" % (
        fit.label, counts.get("outliers", 0), counts.get("swaps", 0), counts.get("dropouts", 0),
        counts.get("whole_clip_dropouts", 0)), fontsize=9)
    top.set_ylabel("marker events")
    bottom.set_ylabel("bridged DOFs")
    bottom.set_xlabel("time (s)")
    bottom.set_xlim(start, end + frame)
    handles = [matplotlib.patches.Patch(color=colours[k], label=label) for k, label in (
        ("dropout", "dropout"), ("swap", "label swap"), ("outlier", "outlier"),
        ("unobserved", "no marker on the DOF"), ("rank", "rank-deficient"))]
    fig.legend(handles=handles, loc="lower center", ncol=5, fontsize=7)
    fig.tight_layout(rect=(0, 0.09, 1, 1))
    save(fig, out, "data_quality_%d.png" % index, written)


def fig2(path, out, written):
    header, data = read_csv_table(path)
    phis = [k for k, h in enumerate(header) if h.startswith("phi_")]
    psis = [k for k, h in enumerate(header) if h.startswith("psi_")]
    if not phis or not psis:
        raise SystemExit("plot_fit: error: %s: expected columns t,phi_*,psi_*" % path)
    t = data[:, 0]
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
    phi = phis[len(phis) // 2]
    psi = psis[len(psis) // 2]
    for k in phis:
        a.plot(t, data[:, k], color="lightgray", lw=0.8)
    a.plot(t, data[:, phi], color="tab:blue", lw=2, label=header[phi])
    a.set_title("B-spline %s (all %d of the level in grey)" % (header[phi], len(phis)), fontsize=10)
    b.plot(t, data[:, psi], color="tab:red", lw=2, label=header[psi])
    b.axhline(0, color="black", lw=0.5)
    b.set_title("wavelet %s (unit L² norm)" % header[psi], fontsize=10)
    for ax in (a, b):
        ax.set_xlabel("normalised time s")
        ax.set_ylabel("value")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Fig. 2: a B-spline and a B-spline wavelet", fontsize=11)
    save(fig, out, "fig2_basis.png", written)


def read_jacobian(path, structural):
    with open(path) as f:
        first = f.readline().split()
        if len(first) < 3 or first[0] != "#":
            raise SystemExit("plot_fit: error: %s: first line must be '# rows cols nnz'" % path)
        rows, cols = int(first[1]), int(first[2])
        values = np.array(f.read().split(), dtype=float).reshape(-1, 3)
    r, c, v = values[:, 0].astype(np.int64), values[:, 1].astype(np.int64), values[:, 2]
    if not structural:
        keep = v != 0
        r, c = r[keep], c[keep]
    return rows, cols, r, c, len(values)


def spy(ax, image, rows, cols, title, xlabel, ylabel):
    ax.imshow(image, cmap="Greys", interpolation="nearest", aspect="auto",
              extent=(-0.5, cols - 0.5, rows - 0.5, -0.5), vmin=0, vmax=1)
    ax.set_title(title, fontsize=10)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)


def fig34(path, out, max_pixels, structural, written):
    rows, cols, r, c, stored = read_jacobian(path, structural)
    what = "stored" if structural else "non-zero"
    # Fig. 3: J, binned.
    br = max(1, math.ceil(rows / max_pixels))
    bc = max(1, math.ceil(cols / max_pixels))
    image = np.zeros((math.ceil(rows / br), math.ceil(cols / bc)))
    image[r // br, c // bc] = 1
    fig, ax = plt.subplots(figsize=(6, 7))
    spy(ax, image, rows, cols,
        "Fig. 3: sparsity of J (%d × %d, %d %s entries, %.2f%%)%s"
        % (rows, cols, len(r), what, 100.0 * len(r) / max(1, rows * cols),
           "\nbinned %d × %d per pixel" % (br, bc) if br * bc > 1 else ""),
        "parameter (column)", "residual (row)")
    save(fig, out, "fig3_jacobian.png", written)
    # Fig. 4: JᵀJ pattern: (a, b) is non-zero where some row has entries in columns a and b.
    nb = math.ceil(cols / bc)
    gram = np.zeros((nb, nb), dtype=np.float64)
    order = np.argsort(r, kind="stable")
    r, c = r[order], c[order] // bc
    chunk = max(1, int(4e6 // max(1, nb)))
    for lo in range(0, rows, chunk):
        a, b = np.searchsorted(r, [lo, lo + chunk])
        if a == b:
            continue
        block = np.zeros((min(chunk, rows - lo), nb), dtype=np.float32)
        block[r[a:b] - lo, c[a:b]] = 1
        gram += block.T @ block
    pattern = (gram > 0).astype(float)
    fig, ax = plt.subplots(figsize=(6.5, 6))
    spy(ax, pattern, cols, cols,
        "Fig. 4: sparsity of JᵀJ (= JᵀJ + λΩ of the paper; %d × %d, %.1f%% non-zero)%s"
        % (cols, cols, 100.0 * pattern.mean(),
           "\nbinned %d × %d per pixel" % (bc, bc) if bc > 1 else ""),
        "parameter", "parameter")
    ax.set_aspect("equal")
    save(fig, out, "fig4_jtj.png", written)


def main(argv=None):
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dirs", nargs="*", metavar="DIR", help="wavefit fit output folders")
    parser.add_argument("--out", required=True, help="folder for the PNG files")
    parser.add_argument("--dof", default=None, help="coordinate of Fig. 5 (default: first joint)")
    parser.add_argument("--truth", default=None,
                        help="truth CSV (`wavefit synth`): drawn in Fig. 5 as a dotted line")
    parser.add_argument("--basis", default=None, help="`wavefit basis --samples` CSV for Fig. 2")
    parser.add_argument("--jacobian", default=None, help="`wavefit fit --dump_jacobian` file")
    parser.add_argument("--structural", action="store_true",
                        help="Fig. 3-4: show every stored entry, also exact zeros")
    parser.add_argument("--max_pixels", type=int, default=800, help="Fig. 3-4 bins per side")
    parser.add_argument("--wavefit", default=os.path.join(SOURCE_DIR, "build", "bin", "wavefit"),
                        help="wavefit program, to read .c3d gaps (default build/bin/wavefit)")
    args = parser.parse_args(argv)
    if not args.dirs and not args.basis and not args.jacobian:
        parser.error("nothing to plot: give fit folders, --basis or --jacobian")

    os.makedirs(args.out, exist_ok=True)
    written, notes = [], []
    fits = []
    for d in args.dirs:
        try:
            fits.append(Fit(d))
        except (OSError, ValueError, KeyError, StopIteration) as e:
            print("plot_fit: error: %s: %s" % (d, e), file=sys.stderr)
            return 1
    if fits:
        unique_labels(fits)
        fig5(fits, args.dof, args.out, args.wavefit, written, notes, args.truth)
        fig6(fits, args.out, written)
        for k, fit in enumerate(fits):
            active_wavelets(fit, k, args.out, written)
        per_marker(fits, args.out, written)
        for k, fit in enumerate(fits):
            lambda_selection(fit, k, args.out, written)
            self_check(fit, k, args.out, written)
            data_quality(fit, k, args.out, written)
    if args.basis:
        fig2(args.basis, args.out, written)
    if args.jacobian:
        fig34(args.jacobian, args.out, args.max_pixels, args.structural, written)
    for note in notes:
        print("plot_fit: note: " + note, file=sys.stderr)
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
