#!/usr/bin/python3
"""Paired differences of the fourteenth try's evaluations (issue 41):
per-shape CD differences, percentile bootstrap of their mean, 10000
resamples, numpy seed 0; CD x10^-2. The ratio is each generation's CD to
its reference over the reference's copy floor. Run from the repository's
root with Debian's numpy:
    /usr/bin/python3 docs/results/reference-stretch-neighbours/paired.py
"""
import csv
import sys

import numpy as np

sys.path.insert(0, "scripts")
from paired_cd import column as read_column, paired as paired_with  # noqa: E402

HERE = "docs/results/reference-stretch-neighbours/variants"
rng = np.random.default_rng(0)


def rows(variant):
    return list(csv.DictReader(open(f"{HERE}/{variant}/samples.csv")))


def column(variant, name):
    return read_column(f"{HERE}/{variant}/samples.csv", name)


def paired(a, b):
    return paired_with(a, b, rng)


def copy_ratio(variant):
    r = [float(x["reference_cd"]) / float(x["reference_floor"]) for x in rows(variant) if x["reference_cd"] not in ("", "n/a")]
    return f"{np.mean(r):.2f}x (median {np.median(r):.2f}x)"


fitted, random, unfitted = "stretch-neighbours-unseen", "stretch-neighbours-unseen-random", "stretch-neighbours-unseen-unfitted"
print(f"stretched pick minus stretched retrieval: {paired(column(fitted, 'cd'), column(fitted, 'retrieval_cd'))}")
print(f"stretched pick minus retrieval: {paired(column(fitted, 'cd'), column(unfitted, 'retrieval_cd'))}")
print(f"random (stretched) minus stretched pick: {paired(column(random, 'cd'), column(fitted, 'cd'))}")
print(f"plain pick minus retrieval: {paired(column(unfitted, 'cd'), column(unfitted, 'retrieval_cd'))}")
print(f"plain pick minus stretched pick: {paired(column(unfitted, 'cd'), column(fitted, 'cd'))}")
for v in (fitted, random, unfitted, "stretch-neighbours-seen-self"):
    print(f"{v}: to its reference / a copy's {copy_ratio(v)}")
snap = "stretch-neighbours-unseen-snap"  # eval --retrieval-fit stretch-snap, after the sweep
print(f"stretch-snap pick minus the stretch-snap lookup: {paired(column(snap, 'cd'), column(snap, 'retrieval_cd'))}")
print(f"stretch-snap pick minus stretched pick: {paired(column(snap, 'cd'), column(fitted, 'cd'))}")
print(f"{snap}: to its reference / a copy's {copy_ratio(snap)}")
