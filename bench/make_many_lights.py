#!/usr/bin/env python3
"""Writes the many-lights scenes (docs/BENCHMARKS_HISTORY.md, "Many lights"); their files are in the
repository, this is how they were made and how to change them.

  data/scenes/bench/office.json     a 20 x 12 m office floor: 96 tube lights in rows and 24
                                    ceiling panels, desks and chairs of boxes, a bunny and a
                                    teapot on desks, a mirror partition
  data/scenes/bench/corridor.json   a 40 m corridor with 40 tubes receding, doors and benches
  data/scenes/many-lights/grid-N.json  one tube repeated on a sqrt(N) x sqrt(N) grid over a
                                    field of pillars (N = 1, 4, 16, 64, 256), the total power
                                    the same for every N

  bench/make_many_lights.py          (run from anywhere; rewrites the files)
"""
import json
import math
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class Boxes:
    """Axis-aligned boxes as one OBJ mesh (12 triangles each)."""

    def __init__(self):
        self.v, self.f = [], []

    def box(self, lo, hi):
        base = len(self.v)
        for i in range(8):
            self.v.append((hi[0] if i & 1 else lo[0], hi[1] if i & 2 else lo[1],
                           hi[2] if i & 4 else lo[2]))
        # Each face as two triangles wound outwards.
        for a, b, c, d in ((0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2),
                           (1, 3, 7, 5)):
            self.f.append((base + a, base + b, base + c))
            self.f.append((base + a, base + c, base + d))

    def write(self, path, comment):
        with open(path, "w") as out:
            out.write("# %s (bench/make_many_lights.py)\n" % comment)
            for v in self.v:
                out.write("v %.4f %.4f %.4f\n" % v)
            for f in self.f:
                out.write("f %d %d %d\n" % (f[0] + 1, f[1] + 1, f[2] + 1))


def quad(corner, u, v, material, name):
    return {"quad": {"corner": corner, "edge_u": u, "edge_v": v}, "material": material,
            "name": name}


def tube(a, b, intensity):
    return {"type": "linear", "a": a, "b": b, "intensity": intensity}


def write_scene(path, scene):
    with open(path, "w") as out:
        json.dump(scene, out, indent=1)
        out.write("\n")


def desk(boxes, x, z, w=1.6, d=0.8, h=0.74):
    boxes.box((x - w / 2, h - 0.04, z - d / 2), (x + w / 2, h, z + d / 2))
    for sx in (-1, 1):
        for sz in (-1, 1):
            lx, lz = x + sx * (w / 2 - 0.06), z + sz * (d / 2 - 0.06)
            boxes.box((lx - 0.03, 0, lz - 0.03), (lx + 0.03, h - 0.04, lz + 0.03))


def chair(boxes, x, z, facing):
    boxes.box((x - 0.23, 0.44, z - 0.23), (x + 0.23, 0.48, z + 0.23))
    boxes.box((x - 0.03, 0, z - 0.03), (x + 0.03, 0.44, z + 0.03))
    bz = z - facing * 0.23
    boxes.box((x - 0.23, 0.48, min(bz, bz - facing * 0.04)), (x + 0.23, 0.95, max(bz, bz - facing * 0.04)))


def office():
    W, D, H = 20.0, 12.0, 3.0
    boxes = Boxes()
    # Desks in pairs facing each other, four clusters of six along x, two rows along z.
    desks = []
    for cx in (-7.0, -2.5, 2.5, 7.0):
        for cz in (-3.0, 2.6):
            for i in (-1, 0, 1):
                for side in (-1, 1):
                    x, z = cx + i * 1.62, cz + side * 0.41
                    desk(boxes, x, z)
                    chair(boxes, x, z + side * 0.75, side)
                    desks.append((x, z))
    # Cabinets along the back wall.
    for i in range(8):
        x = -9.0 + i * 2.4
        boxes.box((x, 0, -5.9), (x + 1.2, 1.1, -5.4))
    boxes.write(os.path.join(ROOT, "data/scenes/bench/office-furniture.obj"),
                "office desks, chairs and cabinets")

    lights = []
    # 96 tubes: 12 rows across z of 8 tubes along x, 1.2 m long, just under the ceiling.
    for row in range(12):
        z = -5.5 + row * 1.0
        for i in range(8):
            x = -9.0 + i * 2.5
            lights.append(tube([x - 0.6, H - 0.05, z], [x + 0.6, H - 0.05, z], [1.6, 1.6, 1.5]))
    # 24 square panels, 0.6 m, between the tube rows: 6 along x, 4 along z.
    for j in range(4):
        z = -4.5 + j * 3.0
        for i in range(6):
            x = -8.3 + i * 3.32
            lights.append({"type": "rect", "corner": [x - 0.3, H - 0.02, z - 0.3],
                           "edge_u": [0.6, 0, 0], "edge_v": [0, 0, 0.6],
                           "radiance": [2.2, 2.2, 2.4]})
    meshes = [
        quad([-W / 2, 0, -D / 2], [0, 0, D], [W, 0, 0], "floor", "floor"),
        quad([-W / 2, H, -D / 2], [W, 0, 0], [0, 0, D], "ceiling", "ceiling"),
        quad([-W / 2, 0, -D / 2], [W, 0, 0], [0, H, 0], "wall", "back wall"),
        quad([-W / 2, 0, D / 2], [0, H, 0], [W, 0, 0], "wall", "front wall"),
        quad([-W / 2, 0, -D / 2], [0, H, 0], [0, 0, D], "wall", "left wall"),
        quad([W / 2, 0, -D / 2], [0, 0, D], [0, H, 0], "wall", "right wall"),
        quad([0.0, 0, -1.2], [0, 0, 2.4], [0, 1.9, 0], "mirror", "mirror partition"),
        {"file": "office-furniture.obj", "material": "furniture", "name": "furniture"},
        {"file": "../../meshes/bunny.obj", "material": "bunny",
         "transform": {"scale": 0.035, "translate": [desks[2][0], 0.74, desks[2][1]]}},
        {"file": "../../meshes/teapot.obj", "material": "teapot",
         "transform": {"scale": 0.06, "rotate": [0, 30, 0], "translate": [desks[9][0], 0.74, desks[9][1]]}},
    ]
    scene = {
        "comment": "An office floor, 20 x 12 m: 96 tube lights in rows and 24 ceiling panels over "
                   "desks, chairs and cabinets, a mirror partition (bench/make_many_lights.py).",
        "camera": {"position": [-9.3, 1.7, 5.5], "look_at": [2.0, 0.6, -2.5], "fov": 70,
                   "resolution": [1024, 1024]},
        "materials": {
            "floor": {"albedo": [0.55, 0.5, 0.45]}, "ceiling": {"albedo": [0.8, 0.8, 0.8]},
            "wall": {"albedo": [0.7, 0.7, 0.68]}, "furniture": {"albedo": [0.6, 0.45, 0.3]},
            "mirror": {"albedo": [0.05, 0.05, 0.05], "mirror": [0.85, 0.85, 0.85]},
            "bunny": {"albedo": [0.7, 0.7, 0.7]}, "teapot": {"albedo": [0.5, 0.6, 0.7]}},
        "meshes": meshes,
        "lights": lights,
        "integrator": {"type": "adaptive", "reflection_depth": 1},
    }
    write_scene(os.path.join(ROOT, "data/scenes/bench/office.json"), scene)


def corridor():
    L, Wd, H = 40.0, 2.4, 2.8
    boxes = Boxes()
    # Door frames and recessed doors on both walls, benches and bins along the walls.
    for i in range(10):
        z = -2.0 - i * 4.0
        for side in (-1, 1):
            x = side * Wd / 2
            boxes.box((min(x, x - side * 0.1), 0, z - 0.55), (max(x, x - side * 0.1), 2.15, z - 0.5))
            boxes.box((min(x, x - side * 0.1), 0, z + 0.5), (max(x, x - side * 0.1), 2.15, z + 0.55))
            boxes.box((min(x, x - side * 0.1), 2.1, z - 0.55), (max(x, x - side * 0.1), 2.15, z + 0.55))
        if i % 2 == 0:
            boxes.box((-Wd / 2 + 0.05, 0.42, z - 2.6), (-Wd / 2 + 0.45, 0.46, z - 1.2))
            for dz in (-2.5, -1.3):
                boxes.box((-Wd / 2 + 0.1, 0, z + dz - 0.03), (-Wd / 2 + 0.4, 0.42, z + dz + 0.03))
        else:
            boxes.box((Wd / 2 - 0.4, 0, z - 2.3), (Wd / 2 - 0.1, 0.7, z - 2.0))
    boxes.write(os.path.join(ROOT, "data/scenes/bench/corridor-fittings.obj"),
                "corridor door frames, benches and bins")
    lights = []
    for i in range(40):
        z = -0.5 - i * 1.0
        lights.append(tube([-0.6, H - 0.05, z], [0.6, H - 0.05, z], [1.2, 1.2, 1.1]))
    meshes = [
        quad([-Wd / 2, 0, -L], [0, 0, L], [Wd, 0, 0], "floor", "floor"),
        quad([-Wd / 2, H, -L], [Wd, 0, 0], [0, 0, L], "ceiling", "ceiling"),
        quad([-Wd / 2, 0, -L], [0, H, 0], [0, 0, L], "wall", "left wall"),
        quad([Wd / 2, 0, -L], [0, 0, L], [0, H, 0], "wall", "right wall"),
        quad([-Wd / 2, 0, -L], [Wd, 0, 0], [0, H, 0], "wall", "end wall"),
        {"file": "corridor-fittings.obj", "material": "fittings", "name": "fittings"},
        {"file": "../../meshes/teapot.obj", "material": "teapot",
         "transform": {"scale": 0.1, "translate": [0.3, 0, -6.5]}},
    ]
    scene = {
        "comment": "A corridor 40 m long with 40 tube lights receding, door frames, benches and "
                   "bins (bench/make_many_lights.py).",
        "camera": {"position": [0.3, 1.6, 1.5], "look_at": [-0.1, 1.0, -12.0], "fov": 60,
                   "resolution": [1024, 1024]},
        "materials": {
            "floor": {"albedo": [0.45, 0.45, 0.5]}, "ceiling": {"albedo": [0.8, 0.8, 0.8]},
            "wall": {"albedo": [0.7, 0.68, 0.6]}, "fittings": {"albedo": [0.35, 0.3, 0.28]},
            "teapot": {"albedo": [0.7, 0.3, 0.2]}},
        "meshes": meshes,
        "lights": lights,
        "integrator": {"type": "adaptive"},
    }
    write_scene(os.path.join(ROOT, "data/scenes/bench/corridor.json"), scene)


def grid(n):
    side = int(round(math.sqrt(n)))
    S = 16.0
    lights = []
    for j in range(side):
        for i in range(side):
            x = -S / 2 + (i + 0.5) * S / side
            z = -S / 2 + (j + 0.5) * S / side
            lights.append(tube([x - 0.5, 3.0, z], [x + 0.5, 3.0, z],
                               [v * 64.0 / n for v in (1.0, 1.0, 0.95)]))
    scene = {
        "comment": "%d tube lights on a %d x %d grid over a field of pillars, total power the same "
                   "for every count (bench/make_many_lights.py)." % (n, side, side),
        "camera": {"position": [0, 9, 11], "look_at": [0, 0, 0], "fov": 60,
                   "resolution": [1024, 1024]},
        "materials": {"floor": {"albedo": [0.6, 0.6, 0.6]}, "pillar": {"albedo": [0.5, 0.45, 0.4]},
                      "bunny": {"albedo": [0.7, 0.7, 0.7]}},
        "meshes": [quad([-12, 0, -12], [0, 0, 24], [24, 0, 0], "floor", "floor"),
                   {"file": "pillars.obj", "material": "pillar", "name": "pillars"},
                   {"file": "../../meshes/bunny.obj", "material": "bunny",
                    "transform": {"scale": 0.2, "translate": [0, 0, 0]}}],
        "lights": lights,
        "integrator": {"type": "adaptive"},
    }
    write_scene(os.path.join(ROOT, "data/scenes/many-lights/grid-%d.json" % n), scene)


def pillars():
    boxes = Boxes()
    for j in range(7):
        for i in range(7):
            x, z = -7.5 + i * 2.5, -7.5 + j * 2.5
            if abs(x) < 2 and abs(z) < 2:
                continue
            boxes.box((x - 0.15, 0, z - 0.15), (x + 0.15, 1.2, z + 0.15))
    boxes.write(os.path.join(ROOT, "data/scenes/many-lights/pillars.obj"), "a field of pillars")


if __name__ == "__main__":
    office()
    corridor()
    pillars()
    for n in (1, 4, 16, 64, 256):
        grid(n)
