#!/usr/bin/python3
"""Issue 41, a check made on 2026-12-25: how much nearer would the stretched
retrieval lie if its vertices were moved onto the cloud? The 64 unseen shapes'
meshes of an eval folder made with `--retrieval-fit stretch`
(`build/meshlm eval --checkpoint sweeps-out/reference-copy-long-cpu/runs/copy-long-unseen
--quiet --samples 10000 --seed 0 --threads 2 --retrieval generalization-data/meshes/train.h5
--data generalization-data/meshes/eval.h5 --limit 64 --retrieval-fit stretch --out DIR`).
The cloud is 4096 points sampled from the ground truth's surface, a stand-in for the
stored input cloud (eval's folder holds no cloud); CD is this script's own
(4000 points a side, unsquared, both ways), not eval's, so compare its rows only
with each other. Snapping: each vertex farther than d from the cloud moves to its
nearest cloud point; `all, t`: every vertex moves a share t of the way.
Debian's numpy and torch:  /usr/bin/python3 docs/results/reference-snap/snap.py DIR
"""
import glob
import sys

import numpy as np
import torch

torch.set_num_threads(1)


def load_obj(path):
    vertices, faces = [], []
    for line in open(path):
        w = line.split()
        if w and w[0] == "v":
            vertices.append([float(x) for x in w[1:4]])
        elif w and w[0] == "f":
            faces.append([int(x.split("/")[0]) - 1 for x in w[1:4]])
    return np.array(vertices), np.array(faces)


def sample(vertices, faces, n, seed):
    rng = np.random.default_rng(seed)
    a, b, c = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    area = np.linalg.norm(np.cross(b - a, c - a), axis=1) / 2
    i = rng.choice(len(faces), n, p=area / area.sum())
    u, v = rng.random(n), rng.random(n)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    return a[i] + u[:, None] * (b[i] - a[i]) + v[:, None] * (c[i] - a[i])


def nearest(p, q):
    return torch.cdist(torch.from_numpy(p), torch.from_numpy(q)).min(1)


def chamfer(p, q):
    return nearest(p, q).values.mean().item() + nearest(q, p).values.mean().item()


def snapped(vertices, cloud, d=0.01):
    """The vertices farther than d from the cloud, moved to their nearest cloud point."""
    to_cloud = nearest(vertices, cloud)
    far = to_cloud.values.numpy() > d
    moved = vertices.copy()
    moved[far] = cloud[to_cloud.indices.numpy()[far]]
    return moved


def main():
    rows = {}
    for ret in sorted(glob.glob(sys.argv[1] + "/meshes/*.ret.obj")):
        vertices, faces = load_obj(ret)
        truth = load_obj(ret.replace(".ret.obj", ".gt.obj"))
        cloud = sample(*truth, 4096, 1)
        truth_points = sample(*truth, 4000, 2)
        retrieved_points = sample(vertices, faces, 4000, 3)
        rows.setdefault("stretched retrieval", []).append((chamfer(retrieved_points, truth_points), 1.0))
        floor = chamfer(retrieved_points, sample(vertices, faces, 4000, 4))
        to_cloud = nearest(vertices, cloud)
        moves = {f"snap d={d}": to_cloud.values.numpy() > d for d in (0.01, 0.02, 0.04)}
        moves.update({f"all, t={t}": t for t in (0.5, 1.0)})
        for name, move in moves.items():
            moved = vertices.copy()
            target = cloud[to_cloud.indices.numpy()]
            if isinstance(move, float):
                moved = vertices + move * (target - vertices)
            else:
                moved[move] = target[move]
            points = sample(moved, faces, 4000, 3)
            rows.setdefault(name, []).append((chamfer(points, truth_points), chamfer(points, retrieved_points) / floor))
    base = np.array([cd for cd, _ in rows["stretched retrieval"]])
    print("| 64 unseen shapes | CD x10^-2 (this script's) | nearer than the stretched retrieval | to the stretched retrieval / a copy's |")
    print("|---|---|---|---|")
    for name, values in rows.items():
        cd = np.array([v[0] for v in values])
        ratio = np.array([v[1] for v in values])
        nearer = "" if name == "stretched retrieval" else f"{int((cd < base).sum())} of {len(cd)}"
        print(f"| {name} | {100 * cd.mean():.2f} | {nearer} | {ratio.mean():.2f}x |")


if __name__ == "__main__":
    main()
