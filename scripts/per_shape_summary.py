#!/usr/bin/python3
"""Per-shape figures of eval folders, beyond summary.json's means.

    scripts/per_shape_summary.py [--bins N] EVAL_DIR [EVAL_DIR ...]

For each folder (an `eval --out` or a sweep's variants/NAME), over the rows
of samples.csv that decoded:
  beats retrieval   shapes whose generation's CD is below the retrieved
                    training mesh's (needs `eval --retrieval`)
  CD / floor        median of each shape's CD over its sampling floor, for
                    the generation and for retrieval
  V/F               median vertices per face, generated and ground truth
  faces             median face count, generated and ground truth, and
                    their correlation over shapes: whether a model's face
                    count follows each shape's or is one count for all
  near misses       share of a mesh's vertices that have another vertex at
                    most one bin away (the meshes are written quantized: a
                    bin is 1/BINS of the unit box, BINS 128 unless --bins
                    N; with no two vertices equal, that is a neighbour one
                    bin along one axis), averaged over meshes: vertices an
                    artist would have shared, placed one bin apart
                    (samples.csv's near_misses columns; for folders written
                    before eval had them, meshes/*.gen.obj and *.gt.obj)

The docs' per-shape figures of the generalization study come from here
(docs/results/generalization.md). Debian's numpy: run with /usr/bin/python3.
"""
import csv
import glob
import os
import sys

import numpy as np


def obj_vertices(path):
    with open(path) as f:
        rows = [line.split()[1:4] for line in f if line.startswith("v ")]
    return np.array(rows, dtype=np.float64).reshape(-1, 3)


def near_miss_share(vertices, bins):
    if len(vertices) < 2:
        return 0.0
    d = np.linalg.norm(vertices[:, None, :] - vertices[None, :, :], axis=2)
    np.fill_diagonal(d, np.inf)
    return float((d.min(axis=1) <= 1.0 / bins + 1e-9).mean())


def number(text):
    try:
        return float(text)
    except ValueError:
        return float("nan")


def summarize(folder, bins):
    path = os.path.join(folder, "samples.csv")
    if not os.path.exists(path):
        sys.exit(f"{path}: no such file (is {folder} an eval folder?)")
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["decoded"] == "1"]
    if not rows:
        return f"{folder}: no decoded generation in samples.csv"
    cd = np.array([number(r["cd"]) for r in rows])
    floor = np.array([number(r["floor_cd"]) for r in rows])
    retrieval = np.array([number(r.get("retrieval_cd", "nan")) for r in rows])
    gen_vf = np.array([number(r["num_v"]) / max(number(r["num_f"]), 1) for r in rows])
    gt_vf = np.array([number(r["gt_vertices"]) / max(number(r["gt_faces"]), 1) for r in rows])
    lines = [f"{folder}: {len(rows)} decoded generations"]
    if np.isfinite(retrieval).any():
        beats = int(np.sum(cd < retrieval))
        lines.append(f"  beats retrieval   {beats} of {int(np.isfinite(retrieval).sum())}")
        lines.append(f"  CD / floor        generated {np.nanmedian(cd / floor):.2f}, retrieval {np.nanmedian(retrieval / floor):.2f} (medians)")
    else:
        lines.append(f"  CD / floor        generated {np.nanmedian(cd / floor):.2f} (median; no retrieval column)")
    lines.append(f"  V/F               generated {np.median(gen_vf):.2f}, ground truth {np.median(gt_vf):.2f} (medians)")
    gen_f = np.array([number(r["num_f"]) for r in rows])
    gt_f = np.array([number(r["gt_faces"]) for r in rows])
    corr = np.corrcoef(gen_f, gt_f)[0, 1] if len(rows) > 2 and gen_f.std() > 0 and gt_f.std() > 0 else float("nan")
    lines.append(f"  faces             generated {np.median(gen_f):.0f}, ground truth {np.median(gt_f):.0f} (medians), correlation {corr:.2f}")
    if rows and "near_misses" in rows[0]:
        # eval writes the shares per sample since issue 38: read them, not the meshes/ folder
        # (which may hold an earlier run's files beside this one's).
        with open(path, newline="") as f:
            every = list(csv.DictReader(f))
        gen_nm = np.array([number(r["near_misses"]) for r in rows])
        gt_nm = np.array([number(r["gt_near_misses"]) for r in every])
        lines.append(f"  near misses       generated {np.nanmean(gen_nm):.3f}, ground truth {np.nanmean(gt_nm):.3f} "
                     f"({len(rows)} and {len(every)} meshes, from samples.csv)")
        return "\n".join(lines)
    gen = sorted(glob.glob(os.path.join(folder, "meshes", "*.gen.obj")))
    gt = sorted(glob.glob(os.path.join(folder, "meshes", "*.gt.obj")))
    if gen and gt:
        lines.append(f"  near misses       generated {np.mean([near_miss_share(obj_vertices(p), bins) for p in gen]):.3f}, "
                     f"ground truth {np.mean([near_miss_share(obj_vertices(p), bins) for p in gt]):.3f} "
                     f"({len(gen)} and {len(gt)} meshes)")
    return "\n".join(lines)


if __name__ == "__main__":
    args = sys.argv[1:]
    bins = 128
    if args[:1] == ["--bins"] and len(args) >= 2:
        bins, args = int(args[1]), args[2:]
    if not args:
        sys.exit(__doc__)
    for folder in args:
        print(summarize(folder, bins))
