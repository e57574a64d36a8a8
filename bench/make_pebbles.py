#!/usr/bin/env python3
"""Writes the small-occluder bench scene (docs/BENCHMARKS_HISTORY.md, "Lit, umbra, penumbra"); its files
are in the repository, this is how they were made and how to change them.

  data/scenes/bench/pebbles-small-light.json  a field of 400 pebbles (flattened icospheres,
                                              1.5-4.5 cm) scattered on a floor, lit by one
                                              small rectangular light (10 x 10 cm) 4 m away:
                                              shadows smaller than a 4x4 block and almost hard
  data/scenes/bench/pebbles.obj               the pebbles (one mesh)

  bench/make_pebbles.py                       (run from anywhere; rewrites the files)
"""
import json
import math
import os
import random

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def icosphere(subdivisions):
    """Unit icosphere: vertices and triangles wound outwards."""
    t = (1 + math.sqrt(5)) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t),
         (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9),
         (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    v = [tuple(c / math.sqrt(sum(x * x for x in p)) for c in p) for p in v]
    for _ in range(subdivisions):
        mid = {}

        def middle(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                p = [(v[a][i] + v[b][i]) / 2 for i in range(3)]
                n = math.sqrt(sum(x * x for x in p))
                v.append(tuple(x / n for x in p))
                mid[key] = len(v) - 1
            return mid[key]

        g = []
        for a, b, c in f:
            ab, bc, ca = middle(a, b), middle(b, c), middle(c, a)
            g += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = g
    return v, f


def main():
    rng = random.Random(7)
    unit_v, unit_f = icosphere(1)
    verts, faces = [], []
    placed = []
    while len(placed) < 400:
        x, z = rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2)
        r = rng.uniform(0.015, 0.045)
        if any((x - px) ** 2 + (z - pz) ** 2 < (r + pr) ** 2 for px, pz, pr in placed):
            continue
        placed.append((x, z, r))
        sy = rng.uniform(0.45, 0.8)  # flattened, resting a little sunk into the floor
        yaw = rng.uniform(0, 2 * math.pi)
        c, s = math.cos(yaw), math.sin(yaw)
        sx = rng.uniform(0.8, 1.2)
        base = len(verts)
        for px, py, pz in unit_v:
            ex, ey, ez = px * r * sx, py * r * sy, pz * r
            verts.append((x + c * ex - s * ez, r * sy * 0.8 + ey, z + s * ex + c * ez))
        faces += [(base + a, base + b, base + cc) for a, b, cc in unit_f]
    obj = os.path.join(ROOT, "data/scenes/bench/pebbles.obj")
    with open(obj, "w") as out:
        out.write("# 400 pebbles on a floor: bench/make_pebbles.py\n")
        for p in verts:
            out.write("v %.5f %.5f %.5f\n" % p)
        for a, b, cc in faces:
            out.write("f %d %d %d\n" % (a + 1, b + 1, cc + 1))
    scene = {
        "comment": "400 pebbles (1.5-4.5 cm) on a floor under one small distant light (10 cm, "
                   "4 m away): many small, almost hard shadows inside 4x4 blocks "
                   "(bench/make_pebbles.py).",
        "camera": {"position": [0, 2.0, 2.0], "look_at": [0, 0, -0.1], "fov": 40,
                   "resolution": [1024, 1024]},
        "materials": {"floor": {"albedo": [0.7, 0.7, 0.7]},
                      "pebbles": {"albedo": [0.55, 0.5, 0.45]}},
        "meshes": [
            {"quad": {"corner": [-40, 0, -40], "edge_u": [0, 0, 80], "edge_v": [80, 0, 0]},
             "material": "floor", "name": "floor"},
            {"file": "pebbles.obj", "material": "pebbles", "name": "pebbles"},
        ],
        "lights": [{"type": "rect", "corner": [3.0, 2.2, -1.6], "edge_u": [0.1, 0, 0],
                    "edge_v": [0, 0, 0.1], "radiance": [3000, 3000, 3000]}],
        "integrator": {"type": "adaptive"},
    }
    with open(os.path.join(ROOT, "data/scenes/bench/pebbles-small-light.json"), "w") as out:
        json.dump(scene, out, indent=1)
        out.write("\n")
    print("wrote %s (%d triangles)" % (obj, len(faces)))


if __name__ == "__main__":
    main()
