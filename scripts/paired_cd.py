#!/usr/bin/python3
"""Paired per-shape differences of two eval folders' samples.csv columns,
for the results pages' scripts: the mean of the differences (x10^-2) with
its percentile bootstrap interval (10000 resamples of the shapes both
have) and how many shapes the first is nearer on. Import it:
    sys.path.insert(0, "scripts"); from paired_cd import column, paired
"""
import csv

import numpy as np


def column(samples_csv, name):
    """uid -> value of `name` in a samples.csv, rows without one left out."""
    return {r["uid"]: float(r[name]) for r in csv.DictReader(open(samples_csv)) if r[name] not in ("", "n/a")}


def paired(a, b, rng):
    """a minus b over the uids both have, x10^-2, as 'mean [lo, hi], n of N nearer'."""
    uids = sorted(set(a) & set(b))
    d = 100 * np.array([a[u] - b[u] for u in uids])
    means = [d[rng.integers(0, len(d), len(d))].mean() for _ in range(10000)]
    lo, hi = np.percentile(means, [2.5, 97.5])
    return f"{d.mean():+.2f} [{lo:.2f}, {hi:.2f}], {int((d < 0).sum())} of {len(d)} nearer"
