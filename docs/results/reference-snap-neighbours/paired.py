#!/usr/bin/python3
"""Paired differences of the fifteenth try's evaluations (issue 41), CD
x10^-2, with scripts/paired_cd.py (numpy seed 0). Run from the repository's
root with Debian's numpy:
    /usr/bin/python3 docs/results/reference-snap-neighbours/paired.py
"""
import csv
import sys

import numpy as np

sys.path.insert(0, "scripts")
from paired_cd import column as read_column, paired as paired_with  # noqa: E402

HERE = "docs/results/reference-snap-neighbours/variants"
FOURTEENTH = "docs/results/reference-stretch-neighbours/variants/stretch-neighbours-unseen-snap/samples.csv"
rng = np.random.default_rng(0)


def column(variant, name):
    return read_column(f"{HERE}/{variant}/samples.csv", name)


def copy_ratio(variant):
    rows = list(csv.DictReader(open(f"{HERE}/{variant}/samples.csv")))
    r = [float(x["reference_cd"]) / float(x["reference_floor"]) for x in rows if x["reference_cd"] not in ("", "n/a")]
    return f"{np.mean(r):.2f}x (median {np.median(r):.2f}x)"


nearest, random = "snap-neighbours-unseen", "snap-neighbours-unseen-random"
print(f"stretch-snap pick minus the stretch-snap lookup: {paired_with(column(nearest, 'cd'), column(nearest, 'retrieval_cd'), rng)}")
print(f"random minus the stretch-snap pick: {paired_with(column(random, 'cd'), column(nearest, 'cd'), rng)}")
print(f"minus the fourteenth try shown the same picks: {paired_with(column(nearest, 'cd'), read_column(FOURTEENTH, 'cd'), rng)}")
for v in (nearest, random, "snap-neighbours-seen-self"):
    print(f"{v}: to its reference / a copy's {copy_ratio(v)}")
