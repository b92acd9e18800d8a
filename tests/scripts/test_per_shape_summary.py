#!/usr/bin/python3
"""scripts/per_shape_summary.py on small eval folders whose answers are
worked out by hand below (its figures are quoted in docs/results/)."""
import csv
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "per_shape_summary.py")
COLUMNS = ["uid", "decoded", "cd", "floor_cd", "retrieval_cd", "num_v", "num_f", "gt_vertices", "gt_faces"]


def write_folder(root, rows, extra_columns=()):
    os.makedirs(root, exist_ok=True)
    with open(os.path.join(root, "samples.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS + list(extra_columns))
        w.writeheader()
        for r in rows:
            w.writerow(r)
    return root


def summary(*args):
    out = subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True)
    if out.returncode != 0:
        raise AssertionError(out.stderr)
    return out.stdout


def row(uid, decoded, cd, floor, retrieval, v, f, gt_v, gt_f, **extra):
    r = dict(uid=uid, decoded=decoded, cd=cd, floor_cd=floor, retrieval_cd=retrieval, num_v=v, num_f=f, gt_vertices=gt_v,
             gt_faces=gt_f)
    r.update(extra)
    return r


class PerShapeSummary(unittest.TestCase):
    def test_known_answers_from_samples_csv(self):
        # Decoded rows: CD/floor 2, 5, 3 (median 3.00, mean 3.33); retrieval/floor 2.5, 1, 5 (median 2.50); the
        # generation is below retrieval on rows a and c; V/F 0.5, 1.5, 1.0 against 0.6, 0.7, 0.4;
        # faces 20, 30, 40 on both sides (correlation 1). Near misses: the decoded rows' 0.1, 0.2,
        # 0.3 (mean 0.200), the ground truths of all four rows 0, 0.1, 0.2, 0.3 (mean 0.150).
        with tempfile.TemporaryDirectory() as tmp:
            folder = write_folder(os.path.join(tmp, "eval"), [
                row("a", 1, 2, 1, 2.5, 10, 20, 12, 20, near_misses=0.1, gt_near_misses=0.1),
                row("b", 1, 5, 1, 1, 45, 30, 21, 30, near_misses=0.2, gt_near_misses=0.2),
                row("c", 1, 6, 2, 10, 40, 40, 16, 40, near_misses=0.3, gt_near_misses=0.3),
                row("d", 0, "n/a", 1, 1, 0, 0, 10, 20, near_misses="n/a", gt_near_misses=0.0),
            ], ["near_misses", "gt_near_misses"])
            out = summary(folder)
        self.assertIn(": 3 decoded generations", out)
        self.assertIn("beats retrieval   2 of 3", out)
        self.assertIn("CD / floor        generated 3.00, retrieval 2.50 (medians)", out)
        self.assertIn("V/F               generated 1.00, ground truth 0.60 (medians)", out)
        self.assertIn("faces             generated 30, ground truth 30 (medians), correlation 1.00", out)
        self.assertIn("near misses       generated 0.200, ground truth 0.150 (3 and 4 meshes, from samples.csv)", out)

    def test_near_misses_from_the_meshes_of_an_older_folder(self):
        # Without samples.csv's near-miss columns, the OBJ files: two of the generation's three
        # vertices are one bin (1/128) apart, none of the ground truth's two.
        with tempfile.TemporaryDirectory() as tmp:
            folder = write_folder(os.path.join(tmp, "old"), [row("a", 1, 2, 1, "n/a", 3, 1, 2, 1)])
            os.makedirs(os.path.join(folder, "meshes"))
            with open(os.path.join(folder, "meshes", "a.gen.obj"), "w") as f:
                f.write(f"v 0 0 0\nv {1 / 128} 0 0\nv 0.5 0.5 0.5\nf 1 2 3\n")
            with open(os.path.join(folder, "meshes", "a.gt.obj"), "w") as f:
                f.write("v 0 0 0\nv 0.5 0 0\n")
            out = summary(folder)
        self.assertIn("CD / floor        generated 2.00 (median; no retrieval column)", out)
        self.assertIn("near misses       generated 0.667, ground truth 0.000 (1 and 1 meshes)", out)

    def test_a_folder_without_samples_is_named(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = subprocess.run([sys.executable, SCRIPT, tmp], capture_output=True, text=True)
        self.assertNotEqual(out.returncode, 0)
        self.assertIn(os.path.join(tmp, "samples.csv") + ": no such file", out.stderr)


if __name__ == "__main__":
    unittest.main()
