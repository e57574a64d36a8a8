#!/usr/bin/env python3
"""Renders a mesh built in NumPy beside one read from a file, under an area light, and writes a
linear EXR and a display PNG: the Python module's main steps in one script.

    PYTHONPATH=build/python python3 examples/python/render_mesh.py data/meshes/bunny.obj out
"""

import argparse
import sys

import numpy as np

import penumbra


def pedestal(radius, height, sides=48):
    """A closed cylinder as NumPy arrays: positions (n, 3) and indices (m, 3)."""
    angles = np.linspace(0, 2 * np.pi, sides, endpoint=False)
    ring = np.stack([radius * np.cos(angles), np.zeros(sides), radius * np.sin(angles)], axis=1)
    positions = np.concatenate([ring, ring + [0, height, 0], [[0, 0, 0], [0, height, 0]]])
    i = np.arange(sides)
    j = (i + 1) % sides
    bottom, top = 2 * sides, 2 * sides + 1
    indices = np.concatenate([
        np.stack([i, i + sides, j], axis=1), np.stack([j, i + sides, j + sides], axis=1),  # side
        np.stack([np.full(sides, bottom), i, j], axis=1),                                 # floor
        np.stack([np.full(sides, top), j + sides, i + sides], axis=1)])                   # lid
    return positions.astype(np.float32), indices.astype(np.uint32)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("mesh", help="a mesh file (OBJ, PLY, OFF, STL, OM, glTF)")
    parser.add_argument("out", help="output name: OUT.exr and OUT.png are written")
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--view", default="", help="an OCIO view (default: the config's)")
    args = parser.parse_args()

    # The bare-mesh rig (camera, ground, key light, sky), as `penumbra render MESH` makes it.
    scene = penumbra.load_scene(args.mesh)
    (lo, hi) = scene.meshes[-1].bounds
    size = max(h - l for l, h in zip(lo, hi))

    # A pedestal from NumPy, under the mesh, which is lifted onto it through its array view.
    positions, indices = pedestal(0.45 * size, 0.15 * size)
    centre = [(l + h) / 2 for l, h in zip(lo, hi)]
    positions += [centre[0], lo[1], centre[2]]
    stone = scene.add_material(penumbra.Material(name="stone", albedo=(0.5, 0.48, 0.45)))
    scene.add_mesh(penumbra.Mesh(positions, indices), material=stone, name="pedestal")
    scene.meshes[-2].positions[:, 1] += 0.15 * size  # the file's mesh, edited in place

    # Frame the taller scene: the camera backs off along its own direction.
    cam = scene.camera
    direction = np.subtract(cam.position, cam.look_at)
    cam.position = tuple(np.add(cam.look_at, 1.2 * direction) + [0, 0.1 * size, 0])

    def progress(done, total):
        print(f"\rrendering {100 * done // total:3d}%", end="", file=sys.stderr, flush=True)

    result = penumbra.render(scene, width=args.width, progress=progress)
    print(file=sys.stderr)
    s = result.stats
    print(f"{s['width']}x{s['height']}, {s['visibility_tests_per_pixel']:.2f} visibility "
          f"tests/pixel, render {s['seconds']['render']:.2f} s")

    penumbra.color.write_exr(args.out + ".exr", result)
    display = penumbra.color.transform(result, view=args.view, exposure=scene.exposure)
    penumbra.color.write_png(args.out + ".png", display)
    print(f"wrote {args.out}.exr and {args.out}.png")


if __name__ == "__main__":
    main()
