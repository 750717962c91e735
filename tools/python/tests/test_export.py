# The result's writers (the library's) and GMR's pickle (Python).
import json
import pickle

import numpy as np
import pytest

import wavefit


@pytest.fixture(scope="module")
def result(model, short_clip):
    return wavefit.fit(short_clip, model, max_rounds=1)


def test_unitree_csv(result, model, tmp_path):
    path = tmp_path / "g.csv"
    result.export(path, "unitree_csv")
    rows = np.loadtxt(path, delimiter=",")
    q = result.trajectory.sample(result.frame_times)
    assert rows.shape == (31, 7 + model.num_dofs - 6)
    assert np.allclose(rows[:, :3], q[:, 3:6], atol=1e-8)
    assert np.allclose(rows[:, 7:], q[:, 6:], atol=1e-8)
    assert np.allclose(np.linalg.norm(rows[:, 3:7], axis=1), 1, atol=1e-7)
    result.export(path, "unitree_csv", rate=50)
    assert np.loadtxt(path, delimiter=",").shape[0] == len(result.output_times(50))


def test_trajectory_csv_and_coefficients_json(result, tmp_path):
    result.export(tmp_path / "v.csv", "trajectory_csv", derivative=1)
    table = np.loadtxt(tmp_path / "v.csv", delimiter=",", skiprows=1)
    assert np.allclose(table[:, 1:], result.trajectory.sample(result.frame_times, 1), rtol=1e-7, atol=1e-7)
    result.export(tmp_path / "c.json", "coefficients_json")
    again = wavefit.load_trajectory(str(tmp_path / "c.json"))
    times = np.linspace(0, 0.25, 11)
    assert np.array_equal(again.sample(times, 2), result.trajectory.sample(times, 2))


def test_outputs_directory(result, tmp_path):
    result.export(tmp_path / "out", "outputs", unitree_csv=True)
    for name in ("trajectory.csv", "trajectory_vel.csv", "trajectory_acc.csv", "coefficients.json",
                 "report.json", "markers_fit.trc", "unitree.csv"):
        assert (tmp_path / "out" / name).is_file(), name
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["marker_rms_m"] == result.report["marker_rms_m"] == result.marker_rms_m


def test_gmr_pickle(result, model, tmp_path):
    path = tmp_path / "motion.pkl"
    result.export(path, "gmr_pkl")
    with open(path, "rb") as file:
        motion = pickle.load(file)
    assert set(motion) == {"fps", "root_pos", "root_rot", "dof_pos", "local_body_pos", "link_body_list"}
    q = result.trajectory.sample(result.frame_times)
    assert motion["fps"] == pytest.approx(120.0)
    assert np.array_equal(motion["root_pos"], q[:, 3:6])
    assert np.array_equal(motion["dof_pos"], q[:, 6:])
    assert motion["link_body_list"] == model.body_names
    assert motion["local_body_pos"].shape == (31, len(model.body_names), 3)
    assert np.allclose(motion["local_body_pos"][:, 0], 0, atol=1e-12)
    # xyzw: rotating a vector by the quaternion equals the base rotation of the body poses.
    x, y, z, w = motion["root_rot"].T
    R = np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], -2)
    assert np.allclose(R, model.body_poses(q)[:, 0, :3, :3], atol=1e-12)


def test_out_writes_the_commands_files(model, short_clip, tmp_path):
    # out="DIR" is --out=DIR: the pipeline writes the files, their report is the result's.
    result = wavefit.fit(short_clip, model, max_rounds=1, out=tmp_path, rate=50.0)
    for name in ("report.json", "trajectory.csv", "coefficients.json", "markers_fit.trc"):
        assert (tmp_path / name).is_file(), name
    written = json.loads((tmp_path / "report.json").read_text())
    assert written["options"] == result.report["options"]
    assert written["options"]["rate"] == 50.0 and written["options"]["max_rounds"] == 1
    assert written["marker_rms_m"] == result.report["marker_rms_m"]
    assert np.loadtxt(tmp_path / "trajectory.csv", delimiter=",", skiprows=1).shape[0] == len(result.output_times(50))
    assert result.lambda_selection is None and result.self_check is None and result.uncertainty is None
    assert result.data_quality["outliers"] == written["data_quality"]["counts"]["outliers"]
