#!/usr/bin/python3
"""Paired differences of the evaluations with stretched references against
the plain retrieval row (which these folders do not hold: their retrieval
row is the stretched lookup). Percentile bootstrap, 10000 resamples, numpy
seed 0; CD x10^-2. Run from the repository's root with Debian's numpy:
    /usr/bin/python3 docs/results/reference-stretch/stretched-lookup/paired.py
"""
import csv
import numpy as np

HERE = "docs/results/reference-stretch/stretched-lookup"
# The plain retrieval's per-shape CD on the same 64 unseen shapes and metric seed.
PLAIN = "docs/results/reference-copy-gaps/variants/gaps-unseen/samples.csv"


def column(path, name):
    return {r["uid"]: float(r[name]) for r in csv.DictReader(open(path))}


rng = np.random.default_rng(0)


def paired(a, b):
    uids = sorted(b)
    d = 100 * np.array([a[u] - b[u] for u in uids])
    means = [d[rng.integers(0, len(d), len(d))].mean() for _ in range(10000)]
    lo, hi = np.percentile(means, [2.5, 97.5])
    return f"{d.mean():+.2f} [{lo:.2f}, {hi:.2f}], {int((d < 0).sum())} of {len(d)} nearer"


plain = column(PLAIN, "retrieval_cd")
for model in ["copier", "ninth", "stretch"]:
    samples = f"{HERE}/{model}-unseen/samples.csv"
    generated, stretched = column(samples, "cd"), column(samples, "retrieval_cd")
    print(f"{model}: minus retrieval {paired(generated, plain)}; minus the stretched lookup {paired(generated, stretched)}")
print(f"stretched lookup minus retrieval {paired(column(f'{HERE}/copier-unseen/samples.csv', 'retrieval_cd'), plain)}")
