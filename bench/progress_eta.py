#!/usr/bin/env python3
"""How true the progress ETA is: renders each scene with stderr redirected (progress as lines,
one every --interval seconds), takes the first line at or past 10% (and 25%, 50%), and compares
the time it said was left with the time that was left (the render's end, from --stats).
Prints a Markdown table.

  bench/progress_eta.py [--bin build/app/penumbra] [--size 1536] [--interval 0.5] SCENE...
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

LINE = re.compile(r"^rendering: +(\d+)%, ([0-9.]+) s elapsed, about ([0-9.]+) s left$")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default="build/app/penumbra")
    ap.add_argument("--size", type=int, default=1536)
    ap.add_argument("--interval", type=float, default=0.5)
    ap.add_argument("scenes", nargs="+")
    a = ap.parse_args()
    print("| scene | build + render s | at 10%: said left / was left | error | at 25% | error | at 50% | error |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    worst = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for scene in a.scenes:
            stats = os.path.join(tmp, "stats.json")
            env = dict(os.environ, PENUMBRA_PROGRESS_INTERVAL=str(a.interval))
            run = subprocess.run([a.bin, "render", scene, "-o", os.path.join(tmp, "out.exr"),
                                  "--width", str(a.size), "--height", str(a.size),
                                  "--stats", stats], env=env, capture_output=True, text=True)
            if run.returncode != 0:
                sys.exit(f"{scene}: {run.stderr.strip()}")
            # The lines' clock starts as the render is called: the build, then the tiles.
            seconds = json.load(open(stats))["seconds"]
            total = seconds["build"] + seconds["render"]
            lines = [LINE.match(l) for l in run.stderr.splitlines()]
            lines = [(int(m[1]), float(m[2]), float(m[3])) for m in lines if m]
            cells = []
            for at in (10, 25, 50):
                hit = next((l for l in lines if l[0] >= at), None)
                if not hit:
                    cells += ["-", "-"]
                    continue
                said, left = hit[2], total - hit[1]
                err = abs(said - left) / left if left > 0 else 0
                if at == 10:
                    worst = max(worst, err)
                cells += [f"{said:.1f} / {left:.1f} s ({hit[0]}%)", f"{100 * err:.0f}%"]
            print(f"| {os.path.basename(scene)} | {total:.1f} | " + " | ".join(cells) + " |")
    print(f"\nworst error at 10%: {100 * worst:.0f}%")


if __name__ == "__main__":
    main()
