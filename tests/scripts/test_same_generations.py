#!/usr/bin/python3
"""scripts/same_generations.py on small eval folders whose answers are
worked out by hand below (its figures are quoted in docs/evaluation.md)."""
import csv
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "same_generations.py")


def write_folder(root, shapes):
    """shapes: (uid, cd, mesh text or None) per row."""
    os.makedirs(os.path.join(root, "meshes"), exist_ok=True)
    with open(os.path.join(root, "samples.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["uid", "cd"])
        w.writeheader()
        for i, (uid, cd, mesh) in enumerate(shapes):
            w.writerow({"uid": uid, "cd": cd})
            if mesh is not None:
                with open(os.path.join(root, "meshes", f"{uid}_{i}.gen.obj"), "w") as m:
                    m.write(mesh)
    return root


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True)


class SameGenerations(unittest.TestCase):
    def test_counts_same_meshes_and_pools_the_paired_difference(self):
        with tempfile.TemporaryDirectory() as d:
            a1 = write_folder(os.path.join(d, "a1"), [("x", "0.10", "v 0 0 0\n"), ("y", "0.20", "v 1 0 0\n")])
            b1 = write_folder(os.path.join(d, "b1"), [("x", "0.10", "v 0 0 0\n"), ("y", "0.24", "v 1 1 0\n")])
            a2 = write_folder(os.path.join(d, "a2"), [("z", "0.30", "v 0 0 1\n")])
            b2 = write_folder(os.path.join(d, "b2"), [("z", "0.32", None)])  # no mesh: not the same
            out = run(a1, b1, a2, b2)
            self.assertEqual(out.returncode, 0, out.stderr)
            self.assertIn("1 of 3 generations the same mesh", out.stdout)
            # (0 + 0.04 + 0.02) / 3 = 0.02: +2.000 x10^-2; every resample lies within [0, 0.04].
            self.assertIn("paired over 3 shapes: +2.000 [", out.stdout)

    def test_refuses_folders_of_other_shapes(self):
        with tempfile.TemporaryDirectory() as d:
            a = write_folder(os.path.join(d, "a"), [("x", "0.1", None)])
            b = write_folder(os.path.join(d, "b"), [("w", "0.1", None)])
            out = run(a, b)
            self.assertNotEqual(out.returncode, 0)
            self.assertIn("do not hold the same shapes", out.stderr)


if __name__ == "__main__":
    unittest.main()
