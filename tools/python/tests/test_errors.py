# Bad input raises ValueError (or RuntimeError for an unwritable file) with a one-line message,
# and the interpreter carries on.
import numpy as np
import pytest

import wavefit
from conftest import CLIP, MARKERSET, URDF


def one_line(excinfo):
    message = str(excinfo.value)
    assert message and "\n" not in message
    return message


def test_nan_only_markers(short_clip):
    positions = np.full((10, 41, 3), np.nan)
    with pytest.raises(ValueError) as e:
        wavefit.Markers(positions, short_clip.labels, 120.0)
    assert "no visible marker" in one_line(e)


def test_model_markers_never_visible(model):
    # The model's markers are there but never seen; only a label the model does not take is.
    positions = np.full((10, 3, 3), np.nan)
    positions[:, 2] = 0.5
    markers = wavefit.Markers(positions, model.marker_names[:2] + ["EXTRA"], 120.0)
    with pytest.raises(ValueError) as e:
        wavefit.fit(markers, model)
    assert "<arrays>: no visible observation" in one_line(e)


@pytest.mark.parametrize("shape, words", [
    ((10, 41), "(T, M, 3)"),
    ((10, 41, 2), "(T, M, 3)"),
    ((10, 40, 3), "41 labels"),
    ((1, 41, 3), "at least 2 frames"),
])
def test_wrong_shapes(short_clip, shape, words):
    with pytest.raises(ValueError) as e:
        wavefit.Markers(np.zeros(shape), short_clip.labels, 120.0)
    assert words in one_line(e)


@pytest.mark.parametrize("kwargs, words", [
    (dict(rate=0.0), "rate must be a positive"),
    (dict(rate=float("nan")), "rate must be a positive"),
    (dict(positions=np.full((3, 2, 3), np.inf), labels=["A", "B"]), "infinity"),
    (dict(labels=["A", "A"]), "given twice"),
    (dict(positions="not numbers"), "array of numbers"),
])
def test_bad_marker_arrays(kwargs, words):
    args = dict(positions=np.zeros((3, 2, 3)), labels=["A", "B"], rate=100.0)
    args.update(kwargs)
    with pytest.raises(ValueError) as e:
        wavefit.Markers(**args)
    assert words in one_line(e)


def test_unknown_labels(model):
    markers = wavefit.Markers(np.zeros((5, 2, 3)), ["FOO", "BAR"], 100.0)
    with pytest.raises(ValueError) as e:
        wavefit.fit(markers, model)
    assert "none of the file's 2 marker labels" in one_line(e)


def test_some_unknown_labels_warn(model, short_clip):
    labels = list(short_clip.labels)
    labels[0] = "EXTRA"
    markers = wavefit.Markers(short_clip.positions, labels, short_clip.rate)
    with pytest.warns(UserWarning, match="EXTRA"):
        result = wavefit.fit(markers, model, max_rounds=1)
    assert result.unmatched_labels == ["EXTRA"]


@pytest.mark.parametrize("options, words", [
    (dict(coarse_levle=3), "unknown option 'coarse_levle'"),
    (dict(coarse_level=13), "coarse_level must be 0..12, got 13"),
    (dict(max_level=2), "max_level must be between coarse_level and 14, got 2"),
    (dict(coarse_level="3"), "coarse_level must be an integer, got '3'"),
    ({"lambda": -1.0}, "lambda must be >= 0"),
    (dict(lambda_=float("nan")), "lambda must be >= 0"),
    (dict(smooth_order=4), "smooth_order must be 2 or 3"),
    (dict(max_rounds=0), "max_rounds must be >= 1"),
    (dict(robust_loss="l1"), "robust_loss must be none, huber or cauchy, got 'l1'"),
    # The option table names no option for frame_ik.loss.scale_m, which robust_scale_mm sets too.
    pytest.param(dict(robust_scale_mm=-1.0), "robust_scale_mm must be > 0",
                 marks=pytest.mark.xfail(reason="core: InOptionNames leaves frame_ik.loss.scale_m")),
    (dict(linear_solver="dense_schur"), "linear_solver must be"),
    (dict(max_iterations=0), "max_iterations must be >= 1"),
    (dict(compress_frames=1), "compress_frames must be True or False"),
    (dict(seed=-1), "seed must be >= 0"),
    (dict(joint_limits="hard"), "joint_limits must be none or soft, got 'hard'"),
    (dict(limit_weight=-1), "limit_weight must be a positive number"),
    (dict(limit_margin_deg=[1]), "limit_margin_deg must be a string or a number"),
    (dict(window_seconds=4, window_overlap_seconds=3), "window_overlap_seconds"),
    (dict(lambda_="x"), 'lambda_ must be a number or "auto"'),
    (dict(uncertainty=1), "uncertainty must be True or False, got 1"),
    (dict(robust_scale_mm="30"), "robust_scale_mm must be a number, got '30'"),
    (dict(end=1.0), "end is not a keyword of fit(): pass it to wavefit.read_markers"),
    (dict(markerset="m.csv"), "markerset is not a keyword of fit(): pass it to wavefit.Model.from_urdf"),
    (dict(start=0.5), "start is not a keyword of fit(): pass it to wavefit.read_markers"),
    (dict(marker_map="map.csv"), "marker_map is not a keyword of fit()"),
    (dict(calibration_markers="a.c3d"), "calibration_markers needs calibrate"),
    (dict(calibrate=True), "calibrate needs out"),
])
def test_bad_options_name_the_keyword(model, short_clip, options, words):
    with pytest.raises(ValueError) as e:
        wavefit.fit(short_clip, model, **options)
    assert words in one_line(e)


def test_bad_method_and_progress(model, short_clip):
    with pytest.raises(ValueError, match="method must be wavelet, bspline or sequential, got 'spline'"):
        wavefit.fit(short_clip, model, method="spline")
    with pytest.raises(ValueError, match="progress must be callable"):
        wavefit.fit(short_clip, model, progress=3)


def test_progress_exception_stops_the_fit(model, short_clip):
    calls = []

    def progress(round):
        calls.append(round)
        raise KeyError("stop here")

    with pytest.raises(KeyError, match="stop here"):
        wavefit.fit(short_clip, model, progress=progress)
    assert len(calls) == 1
    assert wavefit.fit(short_clip, model, max_rounds=1).iterations > 0


def test_bad_urdf(tmp_path):
    with pytest.raises(ValueError) as e:
        wavefit.Model.from_urdf(str(tmp_path / "missing.urdf"), MARKERSET)
    assert "missing.urdf" in one_line(e)
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot name='r'><link name='a'/><joint name='j' type='revolute'>")
    with pytest.raises(ValueError) as e:
        wavefit.Model.from_urdf(str(broken), MARKERSET)
    assert "broken.urdf" in one_line(e)
    with pytest.raises(ValueError) as e:
        wavefit.Model.from_urdf(URDF, str(tmp_path / "missing.csv"))
    assert "missing.csv" in one_line(e)
    with pytest.raises(ValueError, match="scale must be positive"):
        wavefit.Model.from_urdf(URDF, MARKERSET, scale=-1.0)


def test_bad_capture_files(tmp_path):
    with pytest.raises(ValueError) as e:
        wavefit.read_markers(str(tmp_path / "missing.c3d"))
    assert "missing.c3d" in one_line(e)
    truncated = tmp_path / "truncated.c3d"
    truncated.write_bytes(open(CLIP, "rb").read()[:700])
    with pytest.raises(ValueError) as e:
        wavefit.read_markers(str(truncated))
    assert "truncated.c3d" in one_line(e)
    with pytest.raises(ValueError, match="end"):
        wavefit.read_markers(CLIP, start=2.0, end=1.0)


def test_bad_kinematics_and_sampling_input(model, short_clip):
    with pytest.raises(ValueError, match=r"q must have shape \(%d,\)" % model.num_dofs):
        model.marker_positions(np.zeros(5))
    with pytest.raises(ValueError, match="q must have shape"):
        model.body_poses(np.zeros((2, 3, model.num_dofs)))
    with pytest.raises(ValueError, match="finite"):
        model.marker_positions(np.full(model.num_dofs, np.nan))
    result = wavefit.fit(short_clip, model, max_rounds=1)
    with pytest.raises(ValueError, match="derivative must be 0, 1 or 2"):
        result.trajectory.sample([0.1], derivative=3)
    with pytest.raises(ValueError, match="times must be finite"):
        result.trajectory.sample([np.nan])
    with pytest.raises(ValueError, match="format must be"):
        result.export("x", "bvh")
    with pytest.raises(RuntimeError):
        result.export("/nonexistent-dir/q.csv", "unitree_csv")
    with pytest.raises(ValueError, match="rate must be between"):
        result.export("x.csv", "unitree_csv", rate=-1)


def test_ctrl_c_stops_the_fit_between_rounds(model):
    import os
    import signal
    import threading

    markers = wavefit.read_markers(CLIP, end=3)
    rounds = []
    # SIGINT while the fit runs in C++ (the full fit takes 4 rounds and seconds).
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            wavefit.fit(markers, model, progress=rounds.append)
    finally:
        timer.cancel()
    assert len(rounds) < 4
