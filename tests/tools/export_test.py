#!/usr/bin/python3
"""End-to-end test of `wavefit fit --export=mjlab_npz,opensim_mot,unitree_csv` on a short synthetic
G1 clip: the files read back with numpy, the body poses against a forward kinematics of our own
here (from the URDF's joint origins and axes, not from wavefit's code), the velocities against
differences, and the one-line errors of bad flags.

Run by ctest (tests/tools/CMakeLists.txt) with WAVEFIT_BIN_DIR set to the folder of the wavefit
program. A few seconds.
"""

import csv
import os
import subprocess
import tempfile
import unittest
import xml.etree.ElementTree as ElementTree

import numpy as np

SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN_DIR = os.environ.get("WAVEFIT_BIN_DIR", os.path.join(SOURCE_DIR, "build", "bin"))
WAVEFIT = os.path.join(BIN_DIR, "wavefit")
URDF = os.path.join(SOURCE_DIR, "configs", "robots", "unitree_g1", "g1_29dof.urdf")
MARKERSET = os.path.join(SOURCE_DIR, "configs", "markersets", "g1_cmu41.csv")
MODEL_FLAGS = ["--model=" + URDF, "--markerset=" + MARKERSET]
RATE = 200


def run(command):
    proc = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          universal_newlines=True, timeout=300)
    if proc.returncode != 0:
        raise AssertionError("%s failed (%d):\n%s\n%s" % (" ".join(command), proc.returncode,
                                                          proc.stdout, proc.stderr))
    return proc


def rotation_matrix(axis_angle):
    """Rodrigues' formula: R = exp([r]x)."""
    angle = np.linalg.norm(axis_angle)
    if angle < 1e-12:
        return np.eye(3)
    k = axis_angle / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def rpy_matrix(rpy):
    """URDF's fixed-axis roll, pitch, yaw: Rz(yaw) Ry(pitch) Rx(roll)."""
    return (rotation_matrix(np.array([0, 0, rpy[2]])) @ rotation_matrix(np.array([0, rpy[1], 0]))
            @ rotation_matrix(np.array([rpy[0], 0, 0])))


def quaternion_matrix(wxyz):
    w, x, y, z = wxyz / np.linalg.norm(wxyz)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


class Urdf:
    """The joint tree of a URDF: enough for the poses of every link."""

    def __init__(self, path):
        root = ElementTree.parse(path).getroot()
        self.joints = []
        children = set()
        for joint in root.findall("joint"):
            origin = joint.find("origin")
            xyz = np.array([float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()])
            rpy = np.array([float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()])
            axis = joint.find("axis")
            axis = np.array([float(v) for v in (axis.get("xyz") if axis is not None else "1 0 0").split()])
            self.joints.append(dict(name=joint.get("name"), type=joint.get("type"),
                                    parent=joint.find("parent").get("link"),
                                    child=joint.find("child").get("link"),
                                    xyz=xyz, rpy=rpy, axis=axis / np.linalg.norm(axis)))
            children.add(self.joints[-1]["child"])
        roots = [link.get("name") for link in root.findall("link") if link.get("name") not in children]
        assert len(roots) == 1, roots
        self.root = roots[0]

    def link_poses(self, R_root, p_root, angles):
        """World rotation and position of every link; `angles` maps movable joint names to q."""
        poses = {self.root: (R_root, p_root)}
        pending = list(self.joints)
        while pending:
            joint = next(j for j in pending if j["parent"] in poses)
            pending.remove(joint)
            R_P, p_P = poses[joint["parent"]]
            R_J, p_J = R_P @ rpy_matrix(joint["rpy"]), p_P + R_P @ joint["xyz"]
            theta = angles.get(joint["name"], 0.0) if joint["type"] != "fixed" else 0.0
            if joint["type"] == "prismatic":
                poses[joint["child"]] = (R_J, p_J + R_J @ (theta * joint["axis"]))
            else:
                poses[joint["child"]] = (R_J @ rotation_matrix(theta * joint["axis"]), p_J)
        return poses


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(v) for v in row] for row in rows[1:]])


class ExportTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="wavefit_export_test_")
        cls.dir = cls.tmp.name
        synth = os.path.join(cls.dir, "synth")
        run([WAVEFIT, "synth"] + MODEL_FLAGS + ["--duration=1", "--noise_mm=0.5", "--seed=5",
                                                "--out=" + synth])
        cls.markers = os.path.join(synth, "markers.trc")
        cls.out = os.path.join(cls.dir, "fit")
        run([WAVEFIT, "fit", "--markers=" + cls.markers] + MODEL_FLAGS +
            ["--out=" + cls.out, "--rate=%d" % RATE, "--limit_mapping=scale",
             "--export=mjlab_npz,opensim_mot,unitree_csv", "--quat_order=wxyz"])
        cls.npz = np.load(os.path.join(cls.out, "motion.npz"))  # no allow_pickle
        cls.names, table = read_csv(os.path.join(cls.out, "trajectory.csv"))
        cls.times, cls.q = table[:, 0], table[:, 1:]
        cls.urdf = Urdf(URDF)

    @classmethod
    def tearDownClass(cls):
        cls.npz.close()
        cls.tmp.cleanup()

    def test_keys_dtypes_and_shapes(self):
        T, J = self.q.shape[0], self.q.shape[1] - 6
        B = len(self.npz["body_names"])
        self.assertEqual(J, 29)
        self.assertEqual(B, 30)  # the G1's 30 links joined by its 29 movable joints
        expected = {"fps": (np.int64, (1,)),
                    "joint_pos": (np.float32, (T, J)), "joint_vel": (np.float32, (T, J)),
                    "body_pos_w": (np.float32, (T, B, 3)), "body_quat_w": (np.float32, (T, B, 4)),
                    "body_lin_vel_w": (np.float32, (T, B, 3)), "body_ang_vel_w": (np.float32, (T, B, 3))}
        self.assertEqual(set(self.npz.files), set(expected) | {"joint_names", "body_names"})
        for key, (dtype, shape) in expected.items():
            self.assertEqual(self.npz[key].dtype, dtype, key)
            self.assertEqual(self.npz[key].shape, shape, key)
        self.assertEqual(self.npz["fps"][0], RATE)
        for key in ("joint_names", "body_names"):
            self.assertEqual(self.npz[key].dtype.kind, "U", key)
        self.assertEqual(list(self.npz["joint_names"]), self.names[7:])
        self.assertEqual(self.npz["body_names"][0], "pelvis")
        np.testing.assert_allclose(self.npz["joint_pos"], self.q[:, 6:], rtol=1e-6, atol=1e-6)

    def test_body_poses_match_an_independent_forward_kinematics(self):
        joint_pos = self.npz["joint_pos"].astype(np.float64)
        joint_names = list(self.npz["joint_names"])
        body_pos, body_quat = self.npz["body_pos_w"], self.npz["body_quat_w"]
        worst_p = worst_R = 0.0
        for k in range(0, len(self.times), 7):
            R_root = rotation_matrix(self.q[k, 0:3])
            p_root = self.q[k, 3:6]
            # Body 0 is the root: its pose is the trajectory's base.
            np.testing.assert_allclose(body_pos[k, 0], p_root, atol=1e-6)
            self.assertLess(np.abs(quaternion_matrix(body_quat[k, 0].astype(np.float64)) - R_root).max(), 1e-6)
            poses = self.urdf.link_poses(R_root, p_root, dict(zip(joint_names, joint_pos[k])))
            for b, name in enumerate(self.npz["body_names"]):
                R, p = poses[str(name)]
                worst_p = max(worst_p, np.abs(body_pos[k, b] - p).max())
                worst_R = max(worst_R, np.abs(quaternion_matrix(body_quat[k, b].astype(np.float64)) - R).max())
        self.assertLess(worst_p, 1e-6)
        self.assertLess(worst_R, 1e-6)
        norms = np.linalg.norm(body_quat.astype(np.float64), axis=2)
        np.testing.assert_allclose(norms, 1, atol=1e-6)

    def test_velocities_agree_with_central_differences(self):
        h = 1.0 / RATE
        eps32 = np.finfo(np.float32).eps
        # Taylor's theorem bounds a central difference's error by h^2 max|x'''| / 6 (the spline
        # is C2 with a piecewise constant x'''), plus the float32 rounding of positions and
        # velocities. x''' from differences of the float64 trajectory_acc.csv (joints) or third
        # differences of the positions (bodies: that difference averages x''' over 3 h and so
        # misses a little of its peaks; a margin of 1.5 covers it). The joints' difference of
        # accelerations averages x''' over 2 h, which misses a little of it where a knot of a fine
        # wavelet lies between two samples (up to 3 % measured): a margin of 1.1.
        _, acc = read_csv(os.path.join(self.out, "trajectory_acc.csv"))
        joint_jerk = np.abs((acc[2:, 7:] - acc[:-2, 7:]) / (2 * h)).max(axis=0)
        for position, velocity, margin in (("joint_pos", "joint_vel", 1.1),
                                           ("body_pos_w", "body_lin_vel_w", 1.5)):
            x = self.npz[position].astype(np.float64)
            v = self.npz[velocity].astype(np.float64)
            if position == "joint_pos":
                jerk = joint_jerk
            else:
                jerk = np.abs(x[3:] - 3 * x[2:-1] + 3 * x[1:-2] - x[:-3]).max(axis=0) / h**3
            bound = h**2 * jerk / 6 + eps32 * np.abs(x).max(axis=0) / h + eps32 * np.abs(v).max(axis=0)
            central = (x[2:] - x[:-2]) / (2 * h)
            self.assertGreater(np.abs(v).max(), 0.5, velocity)  # the clip moves
            error = np.abs(central - v[1:-1])
            self.assertTrue((error <= margin * bound).all(), velocity)
            # A velocity one sample late breaks the bound: the test can tell.
            self.assertFalse((np.abs(central - v[:-2]) <= margin * bound).all(), velocity)
        # Angular velocity: R(t + h) R(t - h)^T = exp(2 h [w]x) to second order. w is a sum of
        # the base's and the joints' rates along unit axes, so its difference error stays within
        # the sum of their bounds (twice, for the rotations' curvature).
        base_jerk = np.abs((acc[2:, 1:4] - acc[:-2, 1:4]) / (2 * h)).max(axis=0)
        angular_bound = 2 * h**2 * (joint_jerk.sum() + base_jerk.sum()) / 6
        quat = self.npz["body_quat_w"].astype(np.float64)
        w = self.npz["body_ang_vel_w"].astype(np.float64)
        worst = 0.0
        for k in range(1, len(self.times) - 1, 5):
            for b in range(quat.shape[1]):
                D = quaternion_matrix(quat[k + 1, b]) @ quaternion_matrix(quat[k - 1, b]).T
                skew = (D - D.T) / 2 / (2 * h)
                worst = max(worst, np.abs(np.array([skew[2, 1], skew[0, 2], skew[1, 0]]) - w[k, b]).max())
        self.assertLess(worst, angular_bound)
        self.assertGreater(np.abs(w).max(), 20 * angular_bound)  # the bound is tighter than the speeds

    def test_mot_file_reads_back_in_degrees(self):
        with open(os.path.join(self.out, "coordinates.mot")) as f:
            lines = f.read().splitlines()
        end = lines.index("endheader")
        header = dict(line.split("=", 1) for line in lines[1:end] if "=" in line)
        self.assertEqual(header["version"], "1")
        self.assertEqual(header["inDegrees"], "yes")
        self.assertEqual(int(header["nRows"]), len(self.times))
        columns = lines[end + 1].split("\t")
        self.assertEqual(columns, self.names)
        self.assertEqual(int(header["nColumns"]), len(columns))
        values = np.array([[float(v) for v in line.split("\t")] for line in lines[end + 2:]])
        self.assertEqual(values.shape, (len(self.times), len(columns)))
        np.testing.assert_allclose(values[:, 0], self.times, atol=1e-9)
        degrees = np.rad2deg(self.q)
        np.testing.assert_allclose(values[:, 1:4], degrees[:, 0:3], rtol=1e-7, atol=1e-6)
        np.testing.assert_allclose(values[:, 4:7], self.q[:, 3:6], rtol=1e-7, atol=1e-9)
        np.testing.assert_allclose(values[:, 7:], degrees[:, 6:], rtol=1e-7, atol=1e-6)

    def test_unitree_csv_has_the_quaternion_wxyz(self):
        rows = np.loadtxt(os.path.join(self.out, "unitree.csv"), delimiter=",")
        self.assertEqual(rows.shape, (len(self.times), 7 + 29))
        np.testing.assert_allclose(rows[:, 0:3], self.q[:, 3:6], atol=1e-8)
        angle = np.linalg.norm(self.q[:, 0:3], axis=1)
        np.testing.assert_allclose(rows[:, 3], np.cos(angle / 2), atol=1e-8)  # w first
        for k in range(0, len(self.times), 10):
            R = quaternion_matrix(rows[k, 3:7])
            self.assertLess(np.abs(R - rotation_matrix(self.q[k, 0:3])).max(), 1e-7)

    def test_breadth_first_reorders_the_bodies_consistently(self):
        out = os.path.join(self.dir, "breadth")
        run([WAVEFIT, "fit", "--markers=" + self.markers] + MODEL_FLAGS +
            ["--out=" + out, "--rate=%d" % RATE, "--limit_mapping=scale", "--export=mjlab_npz",
             "--body_order=breadth_first"])
        with np.load(os.path.join(out, "motion.npz")) as bfs:
            depth_first = list(self.npz["body_names"])
            breadth_first = list(bfs["body_names"])
            self.assertEqual(sorted(breadth_first), sorted(depth_first))
            self.assertNotEqual(breadth_first, depth_first)
            parent = {j["child"]: j["parent"] for j in self.urdf.joints}

            def depth(link):
                return 0 if link == self.urdf.root else 1 + depth(parent[link])
            depths = [depth(str(name)) for name in breadth_first]
            self.assertEqual(depths, sorted(depths))
            for b, name in enumerate(breadth_first):
                d = depth_first.index(name)
                for key in ("body_pos_w", "body_quat_w", "body_lin_vel_w", "body_ang_vel_w"):
                    np.testing.assert_array_equal(bfs[key][:, b], self.npz[key][:, d], key)

    def test_bad_flags_fail_with_one_line_and_no_output(self):
        for flag, named in (("--export=mjlab_npz,bvh", "bvh"), ("--body_order=sideways", "sideways"),
                            ("--quat_order=zyxw", "zyxw"), ("--rate=33.5", "33.5")):
            out = os.path.join(self.dir, "bad")
            command = [WAVEFIT, "fit", "--markers=" + self.markers] + MODEL_FLAGS + [
                "--out=" + out, "--export=mjlab_npz", flag]
            proc = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                  universal_newlines=True, timeout=300)
            self.assertNotEqual(proc.returncode, 0, flag)
            lines = proc.stderr.strip().splitlines()
            self.assertEqual(len(lines), 1, proc.stderr)
            self.assertIn(named, lines[0])
            self.assertFalse(os.path.exists(out), flag)


if __name__ == "__main__":
    unittest.main()
