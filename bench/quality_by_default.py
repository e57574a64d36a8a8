#!/usr/bin/env python3
"""The default render against brute force, judged as a person would: HDR-FLIP over the penumbra
(and its relative RMSE) against a 4096-sample brute-force reference, with render times, for each
scene, run back to back through the `penumbra` command exactly as a user calls it.

    bench/quality_by_default.py [--size 512] [--scenes a,b,...] [--variant NAME='ARGS']...
                                [--binary build/app/penumbra] [--cache bench/cache/quality]
                                [--rounds 3] [--markdown]

Scenes are names under data/scenes/bench/ or paths of scenes and meshes. Each is rendered at
--size pixels wide with: the defaults, brute force at 100 and 16 light samples, and every
--variant (extra render arguments). Times are the render's own (`--stats` seconds.render), the
median of --rounds renders taken in turn; the error of each (deterministic) is measured once.
The reference is cached by scene, size and the scene file's contents.
"""
import argparse
import hashlib
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_SCENES = ["dragon-rect", "bunny-teapot-linear", "armadillo-mixed-mirror", "grille-rect",
                  "pebbles-small-light", "teapot-two-rects", "dragon-small-two-lights",
                  "cube-large-light", "bunny-ground", "teapot-tube", "bunny-teapot-three-lights"]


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
    o = ap.parse_args()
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
        sys.stdout.flush()


if __name__ == "__main__":
    main()
