#!/usr/bin/python3
"""Issue 41: does what a model generates add anything once its vertices are
moved onto the cloud, as the lookup's can be? For each eval folder, each
shape's generation (.gen.obj) and the lookup in that folder (.ret.obj) get
the same move (snap.py's `snapped`, d = 0.01) and are scored against the
truth with snap.py's Chamfer distance, paired per shape (percentile
bootstrap, 10000 resamples, seed 0). The cloud is snap.py's stand-in: 4096
points sampled from the truth. Debian's numpy and torch:
    /usr/bin/python3 docs/results/reference-snap/snap_paired.py NAME=DIR ...
"""
import glob
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from snap import chamfer, load_obj, sample, snapped  # noqa: E402

rng = np.random.default_rng(0)


def interval(d):
    means = [d[rng.integers(0, len(d), len(d))].mean() for _ in range(10000)]
    lo, hi = np.percentile(means, [2.5, 97.5])
    return f"{d.mean():+.2f} [{lo:.2f}, {hi:.2f}]"


def scores(folder):
    rows = []
    for gen in sorted(glob.glob(folder + "/meshes/*.gen.obj")):
        truth = load_obj(gen.replace(".gen.obj", ".gt.obj"))
        cloud = sample(*truth, 4096, 1)
        truth_points = sample(*truth, 4000, 2)
        row = []
        for path in (gen, gen.replace(".gen.obj", ".ret.obj")):
            vertices, faces = load_obj(path)
            row.append(chamfer(sample(vertices, faces, 4000, 3), truth_points))
            row.append(chamfer(sample(snapped(vertices, cloud), faces, 4000, 3), truth_points))
        rows.append(row)
    return 100 * np.array(rows)  # generation, generation snapped, lookup, lookup snapped


print("| eval folder | shapes | generation | snapped | its lookup | lookup snapped | snapped generation minus snapped lookup, paired | nearer |")
print("|---|---|---|---|---|---|---|---|")
for arg in sys.argv[1:]:
    name, folder = arg.split("=", 1)
    s = scores(folder)
    d = s[:, 1] - s[:, 3]
    print(f"| {name} | {len(s)} | {s[:, 0].mean():.2f} | {s[:, 1].mean():.2f} | {s[:, 2].mean():.2f} | {s[:, 3].mean():.2f} | "
          f"{interval(d)} | {int((d < 0).sum())} |")
