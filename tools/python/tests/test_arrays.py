# Markers from numpy arrays, the model's kinematics on arrays.
import numpy as np
import pytest

import wavefit
from conftest import CLIP


def test_read_markers_gives_metres_and_nan_gaps(short_clip):
    positions = short_clip.positions
    assert positions.shape == (31, 41, 3)
    assert short_clip.rate == 120.0
    assert len(short_clip.labels) == 41
    assert np.isfinite(positions).any() and np.all(np.abs(positions[np.isfinite(positions)]) < 10.0)
    assert np.allclose(short_clip.times, np.arange(31) / 120.0)


def test_markers_from_arrays_keep_the_data(short_clip):
    positions = short_clip.positions.copy()
    positions[3, 5] = np.nan
    markers = wavefit.Markers(positions, short_clip.labels, short_clip.rate)
    assert np.array_equal(markers.positions, positions, equal_nan=True)
    assert markers.labels == short_clip.labels
    # A NaN in any coordinate is a gap: the marker is missing in that frame.
    positions[4, 6, 1] = np.nan
    assert np.isnan(wavefit.Markers(positions, short_clip.labels, 120.0).positions[4, 6]).all()


def test_arrays_fit_exactly_as_the_file(model):
    from_file = wavefit.read_markers(CLIP, end=0.5)
    from_arrays = wavefit.Markers(np.array(from_file.positions), list(from_file.labels), from_file.rate)
    a = wavefit.fit(from_file, model)
    b = wavefit.fit(from_arrays, model)
    assert a.iterations == b.iterations
    assert a.marker_rms_m == b.marker_rms_m
    times = a.frame_times
    assert np.array_equal(a.trajectory.sample(times), b.trajectory.sample(times))
    assert np.array_equal(a.coefficients, b.coefficients)
    assert b.report["markers_file"] == ""


def test_marker_positions_and_body_poses(model):
    rng = np.random.default_rng(1)
    q = rng.uniform(-0.3, 0.3, size=(5, model.num_dofs))
    markers = model.marker_positions(q)
    assert markers.shape == (5, len(model.marker_names), 3)
    assert np.array_equal(model.marker_positions(q[2]), markers[2])
    poses = model.body_poses(q)
    assert poses.shape == (5, len(model.body_names), 4, 4)
    # Rigid transforms, the root's at the base position.
    R = poses[:, :, :3, :3]
    assert np.allclose(np.einsum("tbji,tbjk->tbik", R, R), np.eye(3), atol=1e-12)
    assert np.allclose(poses[:, 0, :3, 3], q[:, 3:6])
    # A pure base translation moves every marker by it.
    shifted = q.copy()
    shifted[:, 3:6] += [0.1, -0.2, 0.3]
    assert np.allclose(model.marker_positions(shifted) - markers, [0.1, -0.2, 0.3], atol=1e-12)


def test_dof_names_and_limits(model):
    assert model.dof_names[:6] == ["base_rx", "base_ry", "base_rz", "base_x", "base_y", "base_z"]
    limits = model.joint_limits
    assert limits.shape == (model.num_dofs, 2)
    assert np.all(np.isinf(limits[:6]))
    limited = np.isfinite(limits[:, 0])
    assert limited.any() and np.all(limits[limited, 0] < limits[limited, 1])


def test_registered_terms_and_options_are_listed():
    names = wavefit.option_names()
    for name in ("coarse_level", "max_rounds", "lambda_", "joint_limits", "limit_weight", "window_seconds",
                 "window_overlap_seconds", "robust_scale_mm", "uncertainty", "self_check", "out"):
        assert name in names
    # The input files are the objects' (read_markers, Model.from_urdf), not fit()'s.
    for name in ("markers", "model", "markerset", "scale", "link_scales", "marker_map", "start", "end", "lambda"):
        assert name not in names
    assert len(names) == len(set(names))
    terms = {term["name"]: term for term in wavefit.registered_terms()}
    assert [o["name"] for o in terms["joint_soft_limit"]["options"]] == ["joint_limits", "limit_weight",
                                                                       "limit_margin_deg"]


def test_joint_limits_term_is_on_by_default_and_can_be_disabled(model, short_clip):
    on = wavefit.fit(short_clip, model, max_rounds=1)
    off = wavefit.fit(short_clip, model, max_rounds=1, joint_limits="none")
    assert on.report["options"]["terms"] == ["joint_soft_limit"]
    assert off.report["options"]["terms"] == []


@pytest.mark.parametrize("method", ["wavelet", "bspline", "sequential"])
def test_methods(model, short_clip, method):
    result = wavefit.fit(short_clip, model, method=method, max_rounds=1, level=2)
    q = result.trajectory.sample(result.frame_times)
    assert q.shape == (31, model.num_dofs) and np.isfinite(q).all()
    assert result.report["method"] == method
    assert 0 < result.marker_rms_m < 0.1


def test_jacobian_on_request(model, short_clip, tmp_path):
    assert wavefit.fit(short_clip, model, max_rounds=1).jacobian is None
    # As `wavefit fit --dump_jacobian=FILE`: the Jacobian is computed, kept and written.
    result = wavefit.fit(short_clip, model, max_rounds=1, out=tmp_path, dump_jacobian=tmp_path / "J.txt")
    assert (tmp_path / "J.txt").is_file() and (tmp_path / "report.json").is_file()
    rows, cols, values, shape = result.jacobian
    assert rows.size == cols.size == values.size > 0
    assert rows.max() < shape[0] and cols.max() < shape[1]
    assert np.isfinite(values).all()


def test_link_scales_and_scale_change_the_model():
    from conftest import SOURCE_DIR
    robot = SOURCE_DIR / "configs" / "robots" / "unitree_g1"
    markerset = SOURCE_DIR / "configs" / "markersets" / "g1_cmu41.csv"
    plain = wavefit.Model.from_urdf(robot / "g1_29dof.urdf", markerset)
    scaled = wavefit.Model.from_urdf(robot / "g1_29dof.urdf", markerset, link_scales=robot / "scales_cmu.csv")
    doubled = wavefit.Model.from_urdf(robot / "g1_29dof.urdf", markerset, scale=2.0)
    q = np.zeros(plain.num_dofs)
    assert not np.allclose(plain.marker_positions(q), scaled.marker_positions(q))
    assert np.allclose(doubled.marker_positions(q), 2 * plain.marker_positions(q))
