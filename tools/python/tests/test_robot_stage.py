# A robot model scaled to the performer: wavefit.fit's arrays are the motion the unscaled robot
# executes (the robot stage), as the command line's files are; the scaled fit stays at hand.
import numpy as np

import wavefit
from conftest import CLIP, SOURCE_DIR

G1 = SOURCE_DIR / "configs" / "robots" / "unitree_g1"


def test_scaled_robot_arrays_are_the_robot_stage_motion():
    robot = wavefit.Model.from_urdf(str(G1 / "g1_29dof.urdf"),
                                    str(SOURCE_DIR / "configs" / "markersets" / "g1_cmu41.csv"),
                                    link_scales=str(G1 / "scales_cmu.csv"))
    markers = wavefit.read_markers(CLIP, end=1.0)
    result = wavefit.fit(markers, robot, max_rounds=1)
    first = result.first_stage_trajectory
    assert first is not None
    executed = result.trajectory.sample(result.frame_times, 0)
    scaled = first.sample(result.frame_times, 0)
    assert executed.shape == scaled.shape
    # The real G1 is shorter than the performer-sized one: its pelvis rides lower.
    assert np.median(executed[:, 5]) < np.median(scaled[:, 5]) - 0.1
    assert "robot_stage" in result.report
    # Off by name: the scaled fit is the result.
    plain = wavefit.fit(markers, robot, max_rounds=1, robot_stage="off")
    assert plain.first_stage_trajectory is None
    np.testing.assert_allclose(plain.trajectory.sample(plain.frame_times, 0), scaled, atol=1e-9)
