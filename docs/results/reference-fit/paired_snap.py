#!/usr/bin/python3
"""The stretch-snap lookup (`eval --retrieval-fit stretch-snap`) against the
plain and the stretched lookup, and the copier shown it, on the 64 unseen
shapes: per-shape CD differences, percentile bootstrap of their mean, 10000
resamples, numpy seed 0; CD x10^-2. Run from the repository's root:
    /usr/bin/python3 docs/results/reference-fit/paired_snap.py
"""
import csv
import numpy as np

HERE = "docs/results/reference-fit/variants"


def column(variant, name):
    return {r["uid"]: float(r[name]) for r in csv.DictReader(open(f"{HERE}/{variant}/samples.csv")) if r[name] not in ("", "n/a")}


rng = np.random.default_rng(0)


def paired(a, b):
    uids = sorted(set(a) & set(b))
    d = 100 * np.array([a[u] - b[u] for u in uids])
    means = [d[rng.integers(0, len(d), len(d))].mean() for _ in range(10000)]
    lo, hi = np.percentile(means, [2.5, 97.5])
    return f"{d.mean():+.2f} [{lo:.2f}, {hi:.2f}], {int((d < 0).sum())} of {len(d)} nearer"


plain, stretched, snapped = (column(v, "retrieval_cd") for v in ("copier-unseen", "copier-unseen-fit", "copier-unseen-snap"))
copier = column("copier-unseen-snap", "cd")
print(f"stretch-snap lookup {100 * np.mean(list(snapped.values())):.3f}")
print(f"stretch-snap lookup minus retrieval: {paired(snapped, plain)}")
print(f"stretch-snap lookup minus the stretched lookup: {paired(snapped, stretched)}")
print(f"copier shown it minus it: {paired(copier, snapped)}")
print(f"copier shown it minus retrieval: {paired(copier, plain)}")
