#!/usr/bin/python3
"""tools/scripts/score_data_quality.py on hand-made synth.json / report.json pairs: two swaps of synth that
overlap and share a marker (three labels cycle over the overlap), and reports that undo them, describe
the cycle differently, or exchange labels that were right.

Run by ctest (tests/tools/CMakeLists.txt); needs only python3.
"""

import json
import os
import subprocess
import sys
import tempfile
import unittest

SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCORER = os.path.join(SOURCE_DIR, "tools", "scripts", "score_data_quality.py")
FRAMES = 12

# A and F exchanged over [2, 8), then B and F over [5, 11): over [5, 8) label A holds F's sample,
# F holds B's and B holds A's. One outlier, on label F at frame 6: it displaced B's sample.
SYNTH = {
    "frames": FRAMES,
    "markers": ["A", "B", "F", "X"],
    "gaps": {},
    "dropouts": [],
    "swaps": [{"markers": ["A", "F"], "start": 2, "end": 8}, {"markers": ["B", "F"], "start": 5, "end": 11}],
    "outliers": [{"marker": "F", "frame": 6, "offset_m": [0.1, 0.0, 0.0]}],
}


def report(swaps, outliers):
    return {"data_quality": {
        "swaps": [{"markers": [a, b], "start_frame": s, "end_frame": e} for a, b, s, e in swaps],
        "outliers": [{"marker": m, "frame": f} for m, f in outliers]}}


class ScoreDataQualityTest(unittest.TestCase):
    def score(self, swaps, outliers):
        with tempfile.TemporaryDirectory(prefix="wavefit_score_test_") as tmp:
            synth_path, report_path = os.path.join(tmp, "synth.json"), os.path.join(tmp, "report.json")
            with open(synth_path, "w") as f:
                json.dump(SYNTH, f)
            with open(report_path, "w") as f:
                json.dump(report(swaps, outliers), f)
            out = subprocess.run([sys.executable, SCORER, synth_path, report_path], stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, universal_newlines=True, timeout=60)
            self.assertEqual(out.returncode, 0, out.stderr)
            row = [line for line in out.stdout.splitlines() if report_path in line]
            self.assertEqual(len(row), 1, out.stdout)
            cells = [c.strip() for c in row[0].strip("|").split("|")][1:]
            restored, broken = cells[4].split()
            return {"swap_precision": float(cells[0]), "swap_recall": float(cells[1]), "restored": float(restored),
                    "broken": int(broken.strip("()")), "outlier_precision": float(cells[5])}

    def test_undoing_the_generator_swaps_in_passes_restores_every_label(self):
        # B-F first leaves A-F over [2, 8), which a second pass undoes.
        r = self.score([("B", "F", 5, 11), ("A", "F", 2, 8)], [("B", 6)])
        self.assertEqual(r["swap_precision"], 1.0)
        self.assertEqual(r["swap_recall"], 1.0)
        self.assertEqual(r["restored"], 1.0)
        self.assertEqual(r["broken"], 0)
        # The outlier belongs to B, whose sample label F held there, through both swaps.
        self.assertEqual(r["outlier_precision"], 1.0)

    def test_an_exchange_of_two_labels_of_the_cycle_is_right(self):
        # A-F over [2, 8) leaves A-B over the overlap: a pair synth never swapped, but a step of
        # undoing the cycle.
        r = self.score([("A", "F", 2, 8), ("A", "B", 5, 8), ("B", "F", 8, 11)], [])
        self.assertEqual(r["swap_precision"], 1.0)
        self.assertEqual(r["swap_recall"], 1.0)
        self.assertEqual(r["restored"], 1.0)
        self.assertEqual(r["broken"], 0)

    def test_exchanging_labels_outside_the_cycle_is_wrong_and_breaks_them(self):
        r = self.score([("A", "B", 0, 3), ("A", "F", 2, 8)], [("F", 6)])
        self.assertEqual(r["swap_precision"], 0.5)
        self.assertEqual(r["swap_recall"], 0.5)
        self.assertGreater(r["broken"], 0)
        self.assertLess(r["restored"], 1.0)
        self.assertEqual(r["outlier_precision"], 0.0)


if __name__ == "__main__":
    unittest.main()
