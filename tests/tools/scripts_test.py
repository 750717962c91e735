#!/usr/bin/python3
"""End-to-end test of tools/scripts/compare_solvers.py and tools/scripts/plot_fit.py on a tiny synthetic capture.

Run by ctest (tests/tools/CMakeLists.txt) with WAVEFIT_BIN_DIR set to the folder of the wavefit
program; the source tree is found from this file's path. About 30 s on one core.
"""

import csv
import json
import os
import subprocess
import sys
import tempfile
import unittest

SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN_DIR = os.environ.get("WAVEFIT_BIN_DIR", os.path.join(SOURCE_DIR, "build", "bin"))
WAVEFIT = os.path.join(BIN_DIR, "wavefit")
PYTHON = sys.executable
MODEL = os.path.join(SOURCE_DIR, "configs", "models", "performer.urdf")
MARKERSET = os.path.join(SOURCE_DIR, "configs", "markersets", "performer_cmu41.csv")


def run(command, **kwargs):
    proc = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          universal_newlines=True, timeout=300, **kwargs)
    if proc.returncode != 0:
        raise AssertionError("%s failed (%d):\n%s\n%s" % (" ".join(command), proc.returncode,
                                                          proc.stdout, proc.stderr))
    return proc.stdout


class ScriptsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="wavefit_scripts_test_")
        cls.dir = cls.tmp.name
        cls.synth = os.path.join(cls.dir, "synth")
        run([WAVEFIT, "synth", "--model=" + MODEL, "--markerset=" + MARKERSET, "--duration=1",
             "--noise_mm=1", "--occlusion_rate=0.5", "--seed=3", "--out=" + cls.synth])
        cls.cmp = os.path.join(cls.dir, "cmp")
        capture = "markers=%s,truth=%s,model=%s,markerset=%s,name=tiny" % (
            os.path.join(cls.synth, "markers.trc"), os.path.join(cls.synth, "truth.csv"),
            MODEL, MARKERSET)
        # Three runs: two that work (fast settings) and one that must fail (--degree=9).
        cls.table = run([PYTHON, os.path.join(SOURCE_DIR, "tools", "scripts", "compare_solvers.py"),
                         "--wavefit=" + WAVEFIT, "--out=" + cls.cmp, "--capture", capture,
                         "--flags=--max_rounds=2 --coarse_level=3 --max_level=5 --restarts=2",
                         "--set=method=wavelet, sequential, bspline --degree=9"])

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def rows(self):
        with open(os.path.join(self.cmp, "comparison.csv"), newline="") as f:
            return list(csv.DictReader(f))

    def test_markdown_table_has_every_run_and_the_error(self):
        lines = [l for l in self.table.splitlines() if l.startswith("|")]
        self.assertEqual(len(lines), 2 + 3, self.table)
        header = [c.strip() for c in lines[0].strip("|").split("|")]
        for column in ("wall s", "Ceres iterations", "final cost", "marker RMS mm",
                       "max marker error mm", "RMS jerk rad/s³", "joint RMS deg", "error"):
            self.assertIn(column, header)
        self.assertIn("--degree must be 1..5", self.table)

    def test_csv_numbers_parse_and_failed_row_is_kept(self):
        rows = self.rows()
        self.assertEqual(len(rows), 3)
        ok = [r for r in rows if r["status"] == "ok"]
        failed = [r for r in rows if r["status"] == "failed"]
        self.assertEqual(len(ok), 2)
        self.assertEqual(len(failed), 1)
        self.assertIn("--degree=9", failed[0]["flags"])
        self.assertIn("error", failed[0]["error"])
        for r in ok:
            for key in ("wall_s", "iterations", "final_cost", "marker_rms_mm", "max_error_mm",
                        "rms_jerk_rad_s3", "joint_rms_deg"):
                value = float(r[key])
                self.assertGreaterEqual(value, 0, key)
            # 1 mm noise: the fits are within a few mm and a few degrees of the truth.
            self.assertLess(float(r["marker_rms_mm"]), 5.0)
            self.assertLessEqual(float(r["marker_rms_mm"]), float(r["max_error_mm"]))
            self.assertLess(float(r["joint_rms_deg"]), 10.0)
            self.assertGreater(float(r["joint_rms_deg"]), 0.0)
        by_method = {r["flags"].split()[0]: r for r in ok}
        # The batch fit is smoother than per-frame IK.
        self.assertLess(float(by_method["--method=wavelet"]["rms_jerk_rad_s3"]),
                        float(by_method["--method=sequential"]["rms_jerk_rad_s3"]))

    def test_comparison_plot_is_written(self):
        self.assert_png(os.path.join(self.cmp, "comparison.png"))

    def test_plot_fit_writes_the_figures(self):
        runs = sorted(os.path.join(self.cmp, "runs", d)
                      for d in os.listdir(os.path.join(self.cmp, "runs")))
        fits = [d for d in runs if os.path.exists(os.path.join(d, "report.json"))]
        self.assertEqual(len(fits), 2)
        samples = os.path.join(self.dir, "samples.csv")
        with open(samples, "w") as f:
            f.write(run([WAVEFIT, "basis", "--degree=3", "--level=3", "--samples=401"]))
        jacobian = os.path.join(self.dir, "J.txt")
        run([WAVEFIT, "fit", "--markers=" + os.path.join(self.synth, "markers.trc"),
             "--model=" + MODEL, "--markerset=" + MARKERSET, "--method=bspline", "--level=3",
             "--restarts=2", "--out=" + os.path.join(self.dir, "coarse"),
             "--dump_jacobian=" + jacobian])
        figs = os.path.join(self.dir, "figs")
        out = run([PYTHON, os.path.join(SOURCE_DIR, "tools", "scripts", "plot_fit.py"), "--out=" + figs,
                   "--wavefit=" + WAVEFIT, "--dof=l_elbow_flexion", "--basis=" + samples,
                   "--jacobian=" + jacobian, "--truth=" + os.path.join(self.synth, "truth.csv")]
                  + fits)
        written = [l.strip() for l in out.splitlines() if l.strip()]
        names = sorted(os.path.basename(p) for p in written)
        for expected in ("fig5_l_elbow_flexion.png", "fig6_marker_error.png",
                         "per_marker_rms.png", "fig2_basis.png", "fig3_jacobian.png",
                         "fig4_jtj.png"):
            self.assertIn(expected, names)
        self.assertTrue(any(n.startswith("active_wavelets_") for n in names), names)
        self.assertTrue(any(n.startswith("data_quality_") for n in names), names)
        for path in written:
            self.assert_png(path)

    def test_plot_fit_rejects_an_unknown_dof(self):
        fits = [os.path.join(self.cmp, "runs", d) for d in os.listdir(os.path.join(self.cmp, "runs"))
                if os.path.exists(os.path.join(self.cmp, "runs", d, "report.json"))]
        proc = subprocess.run([PYTHON, os.path.join(SOURCE_DIR, "tools", "scripts", "plot_fit.py"),
                               "--out=" + os.path.join(self.dir, "bad"), "--dof=no_such_joint",
                               fits[0]], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              universal_newlines=True, timeout=120)
        self.assertNotEqual(proc.returncode, 0)
        self.assertIn("no_such_joint", proc.stderr)

    def assert_png(self, path):
        import matplotlib.image
        import numpy as np
        self.assertTrue(os.path.exists(path), path)
        self.assertGreater(os.path.getsize(path), 10000, path)
        image = matplotlib.image.imread(path)
        self.assertGreater(image.shape[0], 200)
        self.assertGreater(image.shape[1], 200)
        # Not blank: a fair number of pixels differ from the background.
        rgb = image[..., :3]
        background = rgb[0, 0]
        differing = np.mean(np.any(np.abs(rgb - background) > 0.1, axis=-1))
        self.assertGreater(differing, 0.01, path)


class BenchTableTest(unittest.TestCase):
    """tools/bench/bench_table.py on Google Benchmark JSON written here (the benchmarks themselves are
    not built by the test build)."""

    def write(self, directory, name, benchmarks):
        with open(os.path.join(directory, name), "w") as f:
            json.dump({"context": {"num_cpus": 2, "mhz_per_cpu": 1000, "library_build_type": "release"},
                       "benchmarks": benchmarks}, f)

    def fit(self, name, cpu, frames, joint, jerk):
        return {"name": name + "/iterations:1/real_time", "run_type": "iteration", "time_unit": "s",
                "real_time": cpu * 1.5, "cpu_time": cpu, "frames": frames, "peak_rss_mb": 100.0,
                "joint_rms_deg": joint, "marker_rms_mm": 1.5, "rms_jerk": jerk, "rounds": 2}

    def test_rows_ratios_and_cost_per_frame(self):
        with tempfile.TemporaryDirectory() as directory:
            self.write(directory, "micro_basis.json", [
                {"name": "BM_BasisLifted/8", "run_type": "iteration", "time_unit": "ns",
                 "real_time": 90.0, "cpu_time": 60.0, "nonzero": 4}])
            self.write(directory, "fit_01.json", [self.fit("fit/wavelet/5s/60Hz", 2.0, 301, 0.5, 100)])
            self.write(directory, "fit_02.json", [self.fit("fit/sequential/5s/60Hz", 0.1, 301, 1.0, 8000)])
            self.write(directory, "fit_03.json", [self.fit("fit/wavelet/20s/60Hz", 12.0, 1201, 0.6, 90)])
            self.write(directory, "fit_04.json", [{"name": "fit/bspline/5s/60Hz/iterations:1/real_time",
                                                   "run_type": "iteration", "error_occurred": True,
                                                   "error_message": "no frame"}])
            table = run([PYTHON, os.path.join(SOURCE_DIR, "tools", "bench", "bench_table.py"), directory])
        self.assertIn("| BM_BasisLifted/8 | 60 ns | 4 |", table)
        self.assertIn("| fit/wavelet/5s/60Hz | 301 | 3.00 | 2.00 | 150 |", table)
        self.assertIn("| fit/bspline/5s/60Hz | failed: no frame", table)
        # 2.0 / 0.1 s, 0.5 / 1.0 deg, 100 / 8000.
        self.assertIn("| wavelet vs sequential, 5s 60Hz | 20.0× | 0.50× | 0.013× |", table)
        # 12 s / 1201 frames against 2 s / 301 frames.
        self.assertIn("| fit/wavelet/20s/60Hz | 9.99 ms | 6.64 ms | 1.50× |", table)


if __name__ == "__main__":
    unittest.main(verbosity=2)
