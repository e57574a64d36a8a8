#!/usr/bin/env python3
"""The default render against brute force, judged as a person would: HDR-FLIP over the penumbra
(and its relative RMSE) against a 4096-sample brute-force reference, with render times, for each
scene, run back to back through the `penumbra` command exactly as a user calls it.

    bench/quality_by_default.py [--size 512] [--scenes a,b,...] [--variant NAME='ARGS']...
                                [--binary build/app/penumbra] [--cache bench/cache/quality]
                                [--rounds 3] [--summary docs/BENCHMARKS.md]

Scenes are names under data/scenes/bench/ or paths of scenes and meshes. Each is rendered at
--size pixels wide with: the defaults, brute force at 100 and 16 light samples, and every
--variant (extra render arguments). Times are the render's own (`--stats` seconds.render), the
median of --rounds renders taken in turn; the error of each (deterministic) is measured once.
The reference is cached by scene, size and the scene file's contents.

With --summary FILE it also writes FILE: the current summary of docs/BENCHMARKS.md, made anew
from this run (the machine, the build, the command, a row per scene and the count of scenes
that meet the bars); what was tried before is in docs/BENCHMARKS_HISTORY.md.
"""
import argparse
import hashlib
import json
import os
import statistics
import subprocess
import sys
import platform
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_SCENES = ["dragon-rect", "bunny-teapot-linear", "armadillo-mixed-mirror", "grille-rect",
                  "pebbles-small-light", "teapot-two-rects", "dragon-small-two-lights",
                  "cube-large-light", "bunny-ground", "teapot-tube", "bunny-teapot-three-lights",
                  "glossy-teapot-rect", "glossy-teapot-tube"]


def scene_path(name):
    if os.path.exists(name):
        return os.path.abspath(name)
    return os.path.join(ROOT, "data", "scenes", "bench", name + ".json")


EXTRA = []


def render(binary, scene, size, out, args):
    stats = out + ".stats.json"
    cmd = [binary, "render", scene, "-o", out, "--width", str(size), "--stats", stats, "-q"] + \
        EXTRA + args
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit("quality_by_default: %s failed:\n%s" % (" ".join(cmd), done.stderr))
    with open(stats) as f:
        s = json.load(f)
    return s


def compare(binary, test, reference):
    cmd = [binary, "compare", test, reference, "--metric", "flip-penumbra", "--json"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode not in (0, 1, 2):
        sys.exit("quality_by_default: %s failed:\n%s" % (" ".join(cmd), done.stderr))
    return json.loads(done.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--scenes", default=",".join(DEFAULT_SCENES))
    ap.add_argument("--variant", action="append", default=[],
                    help="NAME=ARGS: another render to measure, e.g. te01='--target-error 0.01'")
    ap.add_argument("--binary", default=os.path.join(ROOT, "build", "app", "penumbra"))
    ap.add_argument("--cache", default=os.path.join(ROOT, "bench", "cache", "quality"))
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--reference-samples", type=int, default=4096)
    ap.add_argument("--no-brute", action="store_true", help="leave out brute-100 and brute-16")
    ap.add_argument("--keep", help="a folder to keep the renders in (EXR), for looking at them")
    ap.add_argument("--args", default="",
                    help="more arguments for every render, the reference's too (--sky-map M)")
    ap.add_argument("--whole", action="store_true",
                    help="FLIP and RMSE over the whole image, not the penumbra (a sky's shadows)")
    ap.add_argument("--summary", help="write the current summary (docs/BENCHMARKS.md) to this file")
    o = ap.parse_args()
    summary = []
    EXTRA.extend(o.args.split())
    variants = [("defaults", [])]
    if not o.no_brute:
        variants += [("brute-100", ["--integrator", "brute", "--light-samples", "100"]),
                     ("brute-16", ["--integrator", "brute", "--light-samples", "16"])]
    for v in o.variant:
        name, _, args = v.partition("=")
        variants.append((name, args.split()))
    os.makedirs(o.cache, exist_ok=True)
    work = o.keep or tempfile.mkdtemp(prefix="penumbra-quality-")
    os.makedirs(work, exist_ok=True)
    where = "image" if o.whole else "penumbra"
    print("| scene | render | tests/px | %s HDR-FLIP | x brute-100's | %s "
          "| render s | x brute-100's |" % (where, "RMSE" if o.whole else "penumbra rel. RMSE"))
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    for name in o.scenes.split(","):
        scene = scene_path(name)
        with open(scene, "rb") as f:
            key = hashlib.sha256(f.read() + str(o.size).encode() + o.args.encode() +
                                 str(o.reference_samples).encode()).hexdigest()[:16]
        base = os.path.basename(name).rsplit(".", 1)[0]
        reference = os.path.join(o.cache, "%s-%d-%s.exr" % (base, o.size, key))
        if not os.path.exists(reference):
            print("quality_by_default: rendering %s's reference" % base, file=sys.stderr)
            render(o.binary, scene, o.size, reference + ".tmp.exr",
                   ["--integrator", "brute", "--light-samples", str(o.reference_samples),
                    "--sky-samples", str(o.reference_samples)])
            os.replace(reference + ".tmp.exr", reference)
        rows = {}
        times = {v[0]: [] for v in variants}
        for r in range(o.rounds):
            for vname, args in variants:
                out = os.path.join(work, "%s-%s.exr" % (base, vname))
                s = render(o.binary, scene, o.size, out, args)
                times[vname].append(s["seconds"]["render"])
                if r == 0:
                    c = compare(o.binary, out, reference)
                    rows[vname] = (s["visibility_tests_per_pixel"], c)
        brute_time = statistics.median(times["brute-100"]) if "brute-100" in times else None
        which = "mean" if o.whole else "penumbra_mean"
        brute_flip = rows["brute-100"][1]["flip"][which] if "brute-100" in rows else None
        for vname, _ in variants:
            tests, c = rows[vname]
            f = c["flip"]["mean" if o.whole else "penumbra_mean"]
            t = statistics.median(times[vname])
            rel = c.get("rmse" if o.whole else "penumbra_relative_rmse")
            print("| %s | %s | %.2f | %s | %s | %s | %.3f | %s |" % (
                base, vname, tests, "%.4f" % f if f is not None else "n/a",
                "%.2f" % (f / brute_flip) if f is not None and brute_flip else "",
                ("%.4g" % rel if o.whole else "%.2f%%" % (100 * rel)) if rel is not None else "n/a", t,
                "%.2f" % (t / brute_time) if brute_time else ""))
        if "brute-100" in rows and "brute-16" in rows:
            d = lambda v: rows[v][1]["flip"][which]
            summary.append((base, rows["defaults"][0], d("defaults") / d("brute-100"),
                            d("defaults") / d("brute-16"),
                            statistics.median(times["defaults"]) / brute_time))
        sys.stdout.flush()
    if o.summary:
        write_summary(o, summary)


def machine():
    cpu = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    memory = ""
    try:
        with open("/proc/meminfo") as f:
            memory = ", %.0f GiB" % (int(f.readline().split()[1]) / 2**20)
    except (OSError, ValueError, IndexError):
        pass
    return "%d cores (%s)%s, %s" % (os.cpu_count() or 0, cpu, memory, platform.platform())


def write_summary(o, rows):
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip() or "unknown"
    flip_ok = sum(1 for r in rows if r[2] <= 1)
    time_ok = sum(1 for r in rows if r[4] <= 0.5)
    both = sum(1 for r in rows if r[2] <= 1 and r[4] <= 0.5)
    lines = [
        "# Benchmarks: the current summary",
        "",
        "Made by `bench/quality_by_default.py --summary docs/BENCHMARKS.md` at today's defaults; "
        "run it again after a change that moves them. What was tried, measured and changed "
        "before, section by section, is in [BENCHMARKS_HISTORY.md](BENCHMARKS_HISTORY.md) "
        "(the ray throughput, the outputs, where the time goes, the sky, many lights, MPI, the "
        "full suite).",
        "",
        "**Machine**: %s. **Build**: `%s`, Release (`scripts/build`). **Date**: %s." % (
            machine(), commit, time.strftime("%Y-%m-%d")),
        "",
        "**Command**: `bench/quality_by_default.py --size %d --rounds %d --summary "
        "docs/BENCHMARKS.md` (references: brute force at %d samples, cached in "
        "`bench/cache/quality`)." % (o.size, o.rounds, o.reference_samples),
        "",
        "Each scene at its defaults against brute force at 100 and 16 light samples, rendered "
        "in turn through the `penumbra` command; the error is HDR-FLIP over the penumbra "
        "(`penumbra compare --metric flip-penumbra`), the time the median render time of the "
        "rounds. The bars of issue #31: FLIP at most brute-100's, in at most half its time. "
        "On the glossy scenes (`glossy-*`, issue #35) brute force samples the true GGX lobe "
        "with MIS where the light has an area, and the defaults integrate the fitted lobe "
        "(docs/ALGORITHM.md, \"Glossy reflection\": the fit's own error is most of theirs).",
        "",
        "| scene | defaults' tests/px | HDR-FLIP over the penumbra, x brute-100's | x brute-16's "
        "| render time, x brute-100's |",
        "|---|---:|---:|---:|---:|",
    ]
    for base, tests, f100, f16, t in rows:
        lines.append("| %s | %.2f | %.2f | %.2f | %.3f |" % (base, tests, f100, f16, t))
    lines += [
        "",
        "At or below brute-100's HDR-FLIP on %d of %d scenes; in at most half its time on %d; "
        "both on %d." % (flip_ok, len(rows), time_ok, both),
        "",
    ]
    with open(o.summary, "w") as f:
        f.write("\n".join(lines))
    print("quality_by_default: wrote %s" % o.summary, file=sys.stderr)


if __name__ == "__main__":
    main()
