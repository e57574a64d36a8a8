#!/usr/bin/env python3
"""Where the time of a render goes, from process start to files written.

Runs `penumbra render` on each scene with the adaptive integrator and brute force (100 samples),
back to back, and prints a markdown table of the phases (`--stats`: load and its parts, build,
render, output), the tracing/estimating split of the render's thread-seconds (and the shaft
tests' part of estimating), the cost of a
visibility test and how full the 16-wide queries went out. Wall time is the process's, measured
here. With --before, an older build runs each configuration right after this one, so the two
are compared side by side on a shared machine.

    bench/where_the_time_goes.py --size 1024                       # the bench scenes
    bench/where_the_time_goes.py --size 384 --scene bench/assets/dragon_big.ply --repeat 3
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BENCH_SCENES = ["dragon-rect", "bunny-teapot-linear", "armadillo-mixed-mirror"]


def scene_path(name):
    if os.path.exists(name):
        return name
    return os.path.join(ROOT, "data", "scenes", "bench", name + ".json")


def run(binary, scene, integrator, size, work, extra):
    stats = os.path.join(work, "stats.json")
    cmd = [binary, "render", scene, "-o", os.path.join(work, "out.exr"), "--png",
           os.path.join(work, "out.png"), "--stats", stats, "--width", str(size), "--height",
           str(size), "--integrator", integrator, "-q"] + extra
    start = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    with open(stats) as f:
        s = json.load(f)
    s["wall"] = wall
    return s


def median_run(runs):
    """The run whose wall time is the median (its phases belong together)."""
    ordered = sorted(runs, key=lambda s: s["wall"])
    return ordered[len(ordered) // 2]


def row(label, s):
    sec = s["seconds"]
    parts = sec.get("load_parts", {})
    threads = s["thread_seconds"]
    sixteen = [q for q in s.get("occlusion_queries", []) if q["width"] == 16]
    occupancy = f"{100 * sixteen[0]['lane_occupancy']:.1f}%" if sixteen else "-"
    load = f"{sec['load']:.3f}"
    if parts:
        load += " ({:.2f}/{:.2f}/{:.2f}/{:.2f})".format(
            parts["parse"], parts["checks"], parts["transfer"], parts["prepare"])
    shadow = threads.get("shadow_rays", threads["tracing"])
    return (f"| {label} | {s['wall']:.3f} | {load} | {sec['build']:.3f} "
            f"| {sec['render']:.3f} | {sec['output']:.3f} "
            f"| {threads['tracing']:.2f} | {shadow:.2f} | {threads['estimating']:.2f} "
            f"| {threads.get('shafts', 0):.2f} "
            f"| {threads['estimating'] / threads['tracing']:.2f} "
            f"| {s['visibility_tests_per_pixel']:.1f} | {s['ns_per_visibility_test']:.0f} "
            f"| {occupancy} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--penumbra", default=os.path.join(ROOT, "build", "app", "penumbra"))
    ap.add_argument("--before", help="an older penumbra binary, run beside this one")
    ap.add_argument("--size", type=int, default=1024, help="image side in pixels")
    ap.add_argument("--repeat", type=int, default=1, help="runs per configuration (median)")
    ap.add_argument("--scene", action="append", help="a scene name or file (default: the bench's)")
    ap.add_argument("--integrator", action="append", help="default: adaptive and brute")
    ap.add_argument("extra", nargs="*", help="more render options, after --")
    a = ap.parse_args()
    scenes = a.scene or BENCH_SCENES
    integrators = a.integrator or ["adaptive", "brute"]
    binaries = [("now", a.penumbra)] + ([("before", a.before)] if a.before else [])
    print(f"{a.size}x{a.size}, median of {a.repeat} (by wall time); seconds. load (parse/checks/"
          "transfer/prepare); tracing = thread-seconds in Embree, shadow = its occlusion part; "
          "shafts = the part of estimating that the shaft tests took; ns/test = shadow thread-ns "
          "per visibility test; occ. = 16-wide lane occupancy.\n")
    print("| scene, integrator, build | wall | load | build | render | output | tracing "
          "| shadow | estimating | shafts | est./trace | tests/px | ns/test | occ. |")
    print("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as work:
        for scene in scenes:
            path = scene_path(scene)
            for integrator in integrators:
                runs = {label: [] for label, _ in binaries}
                for _ in range(a.repeat):
                    for label, binary in binaries:
                        runs[label].append(run(binary, path, integrator, a.size, work, a.extra))
                for label, _ in binaries:
                    name = os.path.splitext(os.path.basename(scene))[0]
                    print(row(f"{name}, {integrator}, {label}", median_run(runs[label])))
                    sys.stdout.flush()


if __name__ == "__main__":
    main()
