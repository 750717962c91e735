# A fit from Python equals `wavefit fit` with the same options: the same library calls, so the
# same numbers, to 1e-9 (in practice bit for bit).
import json
import math
import subprocess

import numpy as np
import pytest

import wavefit
from conftest import BIN_DIR, CLIP, MARKERSET, URDF

# The keywords are the flags' names (both come from the option table). Fewer rounds than the
# default keep the test short; one term option shows the registry's values go through. The second
# case is a windowed fit with a robust loss, the third the per-frame IK, the fourth the analyses:
# the automatic lambda, the self-check and the uncertainty.
CASES = [
    (3.0, ["--max_rounds=2", "--limit_weight=50", "--coarse_level=4"],
     dict(max_rounds=2, limit_weight=50, coarse_level=4)),
    (2.5, ["--max_rounds=1", "--window_seconds=1.5", "--window_overlap_seconds=0.5", "--robust_loss=huber",
           "--robust_scale_mm=30", "--lambda=1e-10", "--max_iterations=20"],
     dict(max_rounds=1, window_seconds=1.5, window_overlap_seconds=0.5, robust_loss="huber", robust_scale_mm=30,
          lambda_=1e-10, max_iterations=20)),
    (1.0, ["--method=sequential", "--restarts=2", "--seed=7", "--joint_limits=none"],
     dict(method="sequential", restarts=2, seed=7, joint_limits="none")),
    (2.0, ["--lambda=auto", "--uncertainty", "--self_check=2"],
     dict(lambda_="auto", uncertainty=True, self_check=2)),
]

TIME_KEYS = {"seconds", "solver_seconds", "total_seconds"}


def assert_same(a, b, where="report"):
    if isinstance(a, dict):
        assert set(a) == set(b), where
        for key in a:
            if key not in TIME_KEYS:
                assert_same(a[key], b[key], where + "." + key)
    elif isinstance(a, list):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, "%s[%d]" % (where, i))
    elif isinstance(a, float) or isinstance(b, float):
        assert math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12), (where, a, b)
    else:
        assert a == b, (where, a, b)


@pytest.mark.parametrize("end, flags, options", CASES)
def test_fit_equals_command_line(tmp_path, end, flags, options):
    out = tmp_path / "cli"
    subprocess.run([str(BIN_DIR / "wavefit"), "fit", "--markers=" + CLIP, "--end=%g" % end, "--model=" + URDF,
                    "--markerset=" + MARKERSET, "--out=" + str(out)] + flags,
                   check=True, capture_output=True)
    cli = json.loads((out / "report.json").read_text())

    model = wavefit.Model.from_urdf(URDF, MARKERSET)
    markers = wavefit.read_markers(CLIP, end=end)
    result = wavefit.fit(markers, model, **options)

    assert abs(result.marker_rms_m - cli["marker_rms_m"]) < 1e-9
    assert result.iterations == cli["iterations"]
    assert len(result.rounds) == len(cli["rounds"])
    report = dict(result.report)
    assert "options_hash" not in report
    cli.pop("options_hash")
    assert_same(report, cli)
    assert report["options"]["terms"] == ([] if options.get("joint_limits") == "none" else ["joint_soft_limit"])
    assert len(report["windows"]) == (2 if end == 2.5 else 0)

    cli_trajectory = wavefit.load_trajectory(str(out / "coefficients.json"))
    times = np.concatenate([result.frame_times, np.linspace(0.0, end, 97) + 0.0013])
    for derivative in (0, 1, 2):
        ours = result.trajectory.sample(times, derivative)
        theirs = cli_trajectory.sample(times, derivative)
        assert ours.shape == (times.size, model.num_dofs)
        scale = max(1.0, np.abs(theirs).max())
        assert np.abs(ours - theirs).max() <= 1e-9 * scale, derivative
    if end == 3.0:
        assert result.coefficients.shape == (result.rounds[-1]["functions"], model.num_dofs)
    if options.get("uncertainty"):
        assert_same_analyses(result, cli, out)
    else:
        assert result.uncertainty is None and result.self_check is None and result.lambda_selection is None


def assert_same_analyses(result, cli, out):
    # sigma on the output times, as the command's trajectory_std.csv (no limit mapping: unscaled).
    header = (out / "trajectory_std.csv").read_text().splitlines()[0].split(",")
    assert header[1:] == result.dof_names
    table = np.loadtxt(out / "trajectory_std.csv", delimiter=",", skiprows=1)
    sigma = result.uncertainty["sigma"]
    assert sigma.shape == (table.shape[0], len(result.dof_names))
    # The file has 9 significant digits.
    assert np.allclose(result.uncertainty["times"], table[:, 0], rtol=1e-8, atol=0)
    assert np.abs(sigma - table[:, 1:]).max() <= 1e-9 * max(1.0, np.abs(table[:, 1:]).max())
    ours = out.parent / "python"
    result.export(ours, "outputs")
    assert (ours / "trajectory_std.csv").read_text() == (out / "trajectory_std.csv").read_text()
    assert result.uncertainty["residual_sigma_m"] == pytest.approx(cli["uncertainty"]["residual_sigma_m"], rel=1e-9)
    chosen = [w["lambda"] for w in result.lambda_selection["windows"]]
    assert chosen == pytest.approx([w["lambda"] for w in cli["lambda_selection"]["windows"]], rel=1e-9)
    assert result.self_check["samples"] == cli["self_check"]["samples"]
    assert result.self_check["fit_rms_m"] == pytest.approx(cli["self_check"]["fit_rms_m"], rel=1e-9)
    for name in ("outliers", "swaps", "dropouts", "bridged_intervals"):
        assert result.data_quality[name] == cli["data_quality"]["counts"][name], name
    assert result.data_quality["median_residual_m"] == pytest.approx(cli["data_quality"]["median_residual_m"],
                                                                     rel=1e-9)


def test_keywords_are_the_commands_flags():
    # Both are made from the option table (and the term registry): no keyword without its flag.
    help_text = subprocess.run([str(BIN_DIR / "wavefit"), "fit", "--help"], capture_output=True, text=True)
    flags = {line.split()[0][2:] for line in (help_text.stdout + help_text.stderr).splitlines()
             if line.startswith("  --")}
    keywords = {"lambda" if name == "lambda_" else name for name in wavefit.option_names()}
    assert keywords <= flags, sorted(keywords - flags)
    assert {"markers", "model", "markerset", "start", "end", "out"} <= flags
