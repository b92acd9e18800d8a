#!/usr/bin/python3
"""How far a change of arithmetic moves generation: pairs of eval folders
over the same shapes and seeds (one run without the change, one with it).

    scripts/same_generations.py BEFORE_DIR AFTER_DIR [BEFORE_DIR AFTER_DIR ...]

Prints how many generations are the same mesh (meshes/*.gen.obj byte for
byte) and the paired CD difference, AFTER minus BEFORE, pooled over every
pair's shapes, with a 95% percentile bootstrap over those shapes (numpy,
seed 0, 2000 resamples). docs/evaluation.md's --kv-bf16 and --bf16 checks
come from here. Debian's numpy: run with /usr/bin/python3.
"""
import csv
import filecmp
import os
import sys

import numpy as np


def rows(folder):
    with open(os.path.join(folder, "samples.csv"), newline="") as f:
        return list(csv.DictReader(f))


def main(argv):
    if len(argv) < 2 or len(argv) % 2:
        sys.exit(__doc__)
    same = total = 0
    differences = []
    for before, after in zip(argv[0::2], argv[1::2]):
        a, b = rows(before), rows(after)
        if [r["uid"] for r in a] != [r["uid"] for r in b]:
            sys.exit(f"{before} and {after} do not hold the same shapes in the same order")
        for i, (ra, rb) in enumerate(zip(a, b)):
            total += 1
            name = f"{ra['uid']}_{i}.gen.obj"
            ma, mb = os.path.join(before, "meshes", name), os.path.join(after, "meshes", name)
            if os.path.exists(ma) and os.path.exists(mb) and filecmp.cmp(ma, mb, shallow=False):
                same += 1
            if ra["cd"] and rb["cd"]:
                differences.append(float(rb["cd"]) - float(ra["cd"]))
    d = np.array(differences)
    rng = np.random.default_rng(0)
    means = rng.choice(d, size=(2000, d.size)).mean(axis=1)
    low, high = np.percentile(means, [2.5, 97.5])
    print(f"{same} of {total} generations the same mesh")
    print(f"CD after minus before, paired over {d.size} shapes: {d.mean() * 100:+.3f} "
          f"[{low * 100:+.3f}, {high * 100:+.3f}] x10^-2")


if __name__ == "__main__":
    main(sys.argv[1:])
