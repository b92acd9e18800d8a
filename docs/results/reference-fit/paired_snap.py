#!/usr/bin/python3
"""The stretch-snap lookup (`eval --retrieval-fit stretch-snap`) against the
plain and the stretched lookup, and the copier shown it, on the 64 unseen
shapes: per-shape CD differences, percentile bootstrap of their mean, 10000
resamples, numpy seed 0; CD x10^-2. Run from the repository's root:
    /usr/bin/python3 docs/results/reference-fit/paired_snap.py
"""
import sys

import numpy as np

sys.path.insert(0, "scripts")
from paired_cd import column as read_column, paired as paired_with  # noqa: E402

HERE = "docs/results/reference-fit/variants"
rng = np.random.default_rng(0)


def column(variant, name):
    return read_column(f"{HERE}/{variant}/samples.csv", name)


def paired(a, b):
    return paired_with(a, b, rng)


plain, stretched, snapped = (column(v, "retrieval_cd") for v in ("copier-unseen", "copier-unseen-fit", "copier-unseen-snap"))
copier = column("copier-unseen-snap", "cd")
print(f"stretch-snap lookup {100 * np.mean(list(snapped.values())):.3f}")
print(f"stretch-snap lookup minus retrieval: {paired(snapped, plain)}")
print(f"stretch-snap lookup minus the stretched lookup: {paired(snapped, stretched)}")
print(f"copier shown it minus it: {paired(copier, snapped)}")
print(f"copier shown it minus retrieval: {paired(copier, plain)}")
