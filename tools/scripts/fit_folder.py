"""What plot_fit.py reads from a `wavefit fit --out` folder and the files its report names: the
report, trajectory, its uncertainty and coefficients (Fit); the capture's marker gaps (a .trc
read directly, a .c3d converted with `wavefit markers`); the markers that depend on a DOF (from
the marker set and the model's URDF). No plotting here.
"""

import csv
import json
import math
import os
import subprocess
import tempfile
import xml.etree.ElementTree as ET

import numpy as np

SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BASE_DOFS = ("base_rx", "base_ry", "base_rz", "base_x", "base_y", "base_z")


class Fit:
    """One fit output folder."""

    def __init__(self, path):
        self.path = path
        with open(os.path.join(path, "report.json")) as f:
            self.report = json.load(f)
        self.header, self.data = read_csv_table(os.path.join(path, "trajectory.csv"))
        std = os.path.join(path, "trajectory_std.csv")
        self.std = read_csv_table(std)[1] if os.path.exists(std) else None
        coefficients = os.path.join(path, "coefficients.json")
        self.coefficients = None
        if os.path.exists(coefficients):
            with open(coefficients) as f:
                self.coefficients = json.load(f)
        method = self.report.get("method", "?")
        options = self.report.get("options", {})
        if method == "bspline":
            self.label = "B-splines, level %s" % options.get("level", "?")
        elif method == "wavelet":
            self.label = "wavelets (adaptive, final)"
        elif method == "sequential":
            self.label = "sequential IK"
        else:
            self.label = method
        self.method = method

    def frame_times(self, values):
        rate = float(self.report["frame_rate_hz"])
        start = float(self.report.get("start_time_s", 0.0))
        return start + np.arange(len(values)) / rate


def read_csv_table(path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = [h.strip() for h in next(reader)]
        data = np.array([[float(x) for x in row] for row in reader if row], dtype=float)
    return header, data


def resolve(path, fit_dir):
    """A path from report.json: as given (relative to the cwd of the fit), else near fit_dir or the tree."""
    if not path:
        return None
    for candidate in (path, os.path.join(fit_dir, path), os.path.join(SOURCE_DIR, path)):
        if os.path.exists(candidate):
            return candidate
    return None


def unique_labels(fits):
    counts = {}
    for fit in fits:
        counts[fit.label] = counts.get(fit.label, 0) + 1
    for fit in fits:
        if counts[fit.label] > 1:
            fit.label = "%s (%s)" % (fit.label, os.path.basename(os.path.normpath(fit.path)))


def read_trc(path):
    """TRC -> (times, {label: visible bool array}). Missing: empty, NaN or exactly (0, 0, 0)."""
    with open(path) as f:
        lines = f.read().splitlines()
    names = lines[3].split("\t")[2:]
    labels = [n.strip() for n in names if n.strip()]
    times, visible = [], []
    for line in lines[5:]:
        fields = line.split("\t")
        if len(fields) < 2 or not fields[0].strip():
            continue
        times.append(float(fields[1]))
        row = []
        for m in range(len(labels)):
            xyz = fields[2 + 3 * m:5 + 3 * m]
            try:
                v = [float(x) for x in xyz]
                ok = len(v) == 3 and all(math.isfinite(x) for x in v) and any(x != 0 for x in v)
            except ValueError:
                ok = False
            row.append(ok)
        visible.append(row)
    visible = np.array(visible, dtype=bool).reshape(len(times), len(labels))
    return np.array(times), {label.split(":")[-1]: visible[:, m] for m, label in enumerate(labels)}


def marker_visibility(fit, wavefit):
    """(times, {marker: visible}) of the capture of `fit`, or None with a reason."""
    markers = resolve(fit.report.get("markers_file"), fit.path)
    if markers is None:
        return None, "markers file %r not found" % fit.report.get("markers_file")
    if markers.lower().endswith(".trc"):
        return read_trc(markers), None
    with tempfile.TemporaryDirectory() as tmp:
        trc = os.path.join(tmp, "markers.trc")
        try:
            proc = subprocess.run([wavefit, "markers", "--markers=" + markers, "--out=" + trc],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                  universal_newlines=True, timeout=120)
        except (OSError, subprocess.TimeoutExpired) as e:
            return None, "cannot convert %s: %s" % (markers, e)
        if proc.returncode != 0 or not os.path.exists(trc):
            return None, "cannot convert %s: %s" % (markers, proc.stderr.strip()[-200:])
        return read_trc(trc), None


def dependent_markers(fit, dof):
    """Markers whose position depends on `dof`: those on the subtree below its joint."""
    markerset = resolve(fit.report.get("markerset_file"), fit.path)
    if markerset is None:
        return None
    marker_link = {}
    with open(markerset) as f:
        rows = [line for line in f if line.strip() and not line.lstrip().startswith("#")]
    for row in csv.DictReader(rows):
        marker_link[row["marker"].strip()] = row["link"].strip()
    if dof in BASE_DOFS:
        return sorted(marker_link)
    model = resolve(fit.report.get("model_file"), fit.path)
    if model is None:
        return None
    root = ET.parse(model).getroot()
    children, child_of_joint = {}, None
    for joint in root.iter("joint"):
        parent = joint.find("parent").get("link")
        child = joint.find("child").get("link")
        children.setdefault(parent, []).append(child)
        if joint.get("name") == dof:
            child_of_joint = child
    if child_of_joint is None:
        return None
    subtree, stack = set(), [child_of_joint]
    while stack:
        link = stack.pop()
        subtree.add(link)
        stack += children.get(link, [])
    return sorted(m for m, link in marker_link.items() if link in subtree)
