#!/usr/bin/env python3
"""What the Python module costs over the command line: the same render of the default scene
through `penumbra render` and through `penumbra.render()` (plus writing the EXR and PNG), in
turn, and the module's import time.

    PYTHONPATH=build/python python3 bench/python_module.py build/app/penumbra [--runs 5]
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("cli", help="the penumbra program")
    parser.add_argument("--scene", default=os.path.join(os.path.dirname(__file__), "..", "data",
                                                        "scenes", "default.json"))
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()

    start = time.perf_counter()
    import penumbra
    import_seconds = time.perf_counter() - start

    rows = {"cli": [], "python": []}
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "x")
        for run in range(args.runs):
            # The command line: its wall clock as a user meets it, its render from --stats.
            start = time.perf_counter()
            subprocess.run([args.cli, "render", args.scene, "-o", out + ".exr", "--png",
                            out + ".png", "--stats", out + ".json", "-q"], check=True)
            wall = time.perf_counter() - start
            with open(out + ".json") as f:
                stats = json.load(f)
            rows["cli"].append((wall, stats["seconds"]["render"]))
            # The module, in this process: load, render, transform, write.
            start = time.perf_counter()
            result = penumbra.render(penumbra.load_scene(args.scene))
            penumbra.color.write_exr(out + ".exr", result)
            penumbra.color.write_png(out + ".png", penumbra.color.transform(result))
            wall = time.perf_counter() - start
            rows["python"].append((wall, result.stats["seconds"]["render"]))
            print(f"run {run + 1}/{args.runs}", file=sys.stderr)

    print(f"import penumbra: {import_seconds:.3f} s")
    print("| path | wall (median) | render (median) |")
    print("|---|---:|---:|")
    for name, values in rows.items():
        print(f"| {name} | {statistics.median(v[0] for v in values):.3f} s | "
              f"{statistics.median(v[1] for v in values):.3f} s |")
    cli_wall = statistics.median(v[0] for v in rows["cli"])
    py_wall = statistics.median(v[0] for v in rows["python"])
    print(f"python / cli wall: {py_wall / cli_wall:.3f}")


if __name__ == "__main__":
    main()
