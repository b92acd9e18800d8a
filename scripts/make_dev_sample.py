#!/usr/bin/python3
"""Writes tests/fixtures/dev-sample/: 20 meshes of the curated dev corpus
(../shared/corpus/dev) with their manifest rows, their reference AMT tokens
(made by the MeshAnything V2 reference code) and their packages' copyright
files, so that the conformance tests run on every clone. Test data only.

Rule, so that a rerun picks the same files: per package (sorted), among its
meshes of 40..400 faces, the smallest and (with more than two) the median by
face count; the first 20 of that list.

    /usr/bin/python3 scripts/make_dev_sample.py [DEV_CORPUS] [OUT]
"""
import csv
import json
import shutil
import sys
from pathlib import Path

dev = Path(sys.argv[1] if len(sys.argv) > 1 else "../shared/corpus/dev")
out = Path(sys.argv[2] if len(sys.argv) > 2 else "tests/fixtures/dev-sample")

with open(dev / "manifest.tsv", newline="") as f:
    rows = list(csv.DictReader(f, delimiter="\t"))
by_package = {}
for r in sorted(rows, key=lambda r: r["file"]):
    if 40 <= int(r["faces"]) <= 400:
        by_package.setdefault(r["package"], []).append(r)
picked = []
for package in sorted(by_package):
    candidates = sorted(by_package[package], key=lambda r: (int(r["faces"]), r["file"]))
    picked.append(candidates[0])
    if len(candidates) > 2:
        picked.append(candidates[len(candidates) // 2])
picked = picked[:20]
names = {r["file"] for r in picked}

out.mkdir(parents=True, exist_ok=True)
for r in picked:
    shutil.copyfile(dev / r["file"], out / r["file"])
with open(out / "manifest.tsv", "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0].keys()), delimiter="\t", lineterminator="\n")
    w.writeheader()
    for r in picked:
        w.writerow(r)
with open(dev / "amt_reference.jsonl") as f, open(out / "amt_reference.jsonl", "w") as g:
    kept = 0
    for line in f:
        if json.loads(line)["name"] in names:
            g.write(line)
            kept += 1
assert kept == len(picked), (kept, len(picked))
(out / "licenses").mkdir(exist_ok=True)
for package in sorted({r["package"] for r in picked}):
    shutil.copyfile(dev / "licenses" / f"{package}.copyright", out / "licenses" / f"{package}.copyright")
print(f"{len(picked)} meshes from {len({r['package'] for r in picked})} packages into {out}")
