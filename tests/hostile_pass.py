#!/usr/bin/env python3
"""A hostile pass over batches, frames, sky maps, configs and MPI: RUNS generated command lines,
as a user who makes mistakes would type them, each checked for what must never happen.

    hostile_pass.py PENUMBRA_BINARY DATA_DIR [--runs 480] [--seed 1] [--mpi] [--keep]

Every run starts in a scratch directory of meshes, scenes, sky maps, OCIO configs and LUTs,
FIFOs, links and outputs that already exist, under names with `{stem}`, `#`, `..` and spaces.
Each run mixes inputs, outputs (new, existing, inputs, links, directories, `-`, patterns),
options (frames, sky, half, strict, configs), closed standard descriptors, a full disk
(PENUMBRA_TEST_WRITE_LIMIT) and signals at random moments. After it:
  - crash: an exit by a signal other than the one sent, or 134/139;
  - hang: no exit within 30 s (SIGTERM is then sent; a run that ignores it is a hang too; one
    waiting for a reader at a FIFO output, as a shell's `>` waits, is not, if SIGTERM ends it);
  - lost file: an input changed, or an existing output changed by a run that failed;
  - false success: exit 0 with a named output missing, empty, or an EXR with NaN or Inf;
  - a temporary left behind.
Prints one line per finding and a summary; exits 1 when any was found.
"""
import argparse
import hashlib
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

TIMEOUT = 30
HERE = os.path.dirname(os.path.abspath(__file__))


def make_exr(path, width, height, rgb):
    """An uncompressed float RGB EXR of one colour, by tests/make_exr.py."""
    subprocess.run([sys.executable, os.path.join(HERE, "make_exr.py"), path, str(width),
                    str(height)] + [repr(v) for v in rgb], check=True)




def setup(work, data):
    """The scratch directory every run starts from; returns (inputs, existing outputs)."""
    bunny = os.path.join(data, "meshes", "bunny.obj")
    for name in ["b.obj", "{stem}.obj", "x{stem}.obj", "h#.obj", "...obj", "with space.obj",
                 "a/m.obj", "b/m.obj", "m.obj"]:
        os.makedirs(os.path.dirname(os.path.join(work, name)) or work, exist_ok=True)
        shutil.copy(bunny, os.path.join(work, name))
    shutil.copy(os.path.join(data, "meshes", "teapot.obj"), os.path.join(work, "teapot.obj"))
    shutil.copy(os.path.join(data, "meshes", "blender_scene.glb"), os.path.join(work, "g.glb"))
    open(os.path.join(work, "tri.stl"), "w").write(
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
        "endloop\nendfacet\nendsolid t\n")
    open(os.path.join(work, "bad.stl"), "w").write(
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\nvertex 0 1 0\n"
        "endloop\nendfacet\nendsolid t\n")
    open(os.path.join(work, "e17.obj"), "w").write("v 9e17 0 0\nv 0 9e17 0\nv 0 0 9e17\nf 1 2 3\n")
    open(os.path.join(work, "e16.obj"), "w").write("v 9e16 0 0\nv 0 9e16 0\nv 0 0 9e16\nf 1 2 3\n")
    scene = open(os.path.join(data, "scenes", "default.json")).read().replace(
        "../meshes/", os.path.join(data, "meshes") + "/")
    open(os.path.join(work, "scene.json"), "w").write(scene)
    open(os.path.join(work, "bright.json"), "w").write(
        scene.replace('"radiance": [', '"radiance": [3e38, 3e38, 3e38, ', 1))
    make_exr(os.path.join(work, "sky.exr"), 16, 8, (1, 1, 1))
    make_exr(os.path.join(work, "square-sky.exr"), 8, 8, (0.5, 0.6, 0.7))
    make_exr(os.path.join(work, "big-sky.exr"), 16, 8, (3e38, 3e38, 3e38))
    make_exr(os.path.join(work, "e10-sky.exr"), 16, 8, (1e10, 1e10, 1e10))
    for name in ("lut.ocio", "lut.spi1d"):
        shutil.copy(os.path.join(HERE, "ocio", name), os.path.join(work, name))
    config = open(os.path.join(work, "lut.ocio")).read()
    open(os.path.join(work, "fifo.ocio"), "w").write(config.replace("lut.spi1d", "fifo.spi1d"))
    for fifo in ["fifo.spi1d", "fifo.exr", "fifo.json"]:
        os.mkfifo(os.path.join(work, fifo))
    os.makedirs(os.path.join(work, "out"), exist_ok=True)
    os.makedirs(os.path.join(work, "dir.exr"), exist_ok=True)
    os.symlink(".", os.path.join(work, "self"))
    os.symlink("b.obj", os.path.join(work, "link.obj"))
    # Outputs that already exist, one hard-linked.
    subprocess.run([BIN, "render", os.path.join(work, "b.obj"), "-o", os.path.join(work, "old.exr"),
                    "--width", "8", "--height", "8", "-q"], check=True)
    shutil.copy(os.path.join(work, "old.exr"), os.path.join(work, "keep.exr"))
    os.link(os.path.join(work, "keep.exr"), os.path.join(work, "keep-link.exr"))
    open(os.path.join(work, "keep.png"), "w").write("good png")
    open(os.path.join(work, "keep.json"), "w").write("good json")


INPUTS = ["b.obj", "{stem}.obj", "x{stem}.obj", "h#.obj", "...obj", "with space.obj", "a/m.obj",
          "b/m.obj", "m.obj", "teapot.obj", "g.glb", "tri.stl", "bad.stl", "e17.obj", "e16.obj",
          "scene.json", "bright.json", "link.obj", "fifo.json", "missing.obj"]
# The ordinary names come several times: most runs get far enough to render and write.
EXR_OUTPUTS = ["o.exr"] * 4 + ["out/{stem}.exr"] * 4 + ["out/{stem}_####.exr"] * 3 + ["o.exr", "out/{stem}.exr", "out/{stem}_####.exr", "out/#_{stem}.exr", "frame_#.exr",
               "keep.exr", "keep-link.exr", "old.exr", "dir.exr", "fifo.exr", "self/o.exr",
               "nodir/o.exr", "b.obj", "{stem}/x.exr", "x.png"]
PNG_OUTPUTS = ["o.png"] * 3 + ["out/{stem}_####.png"] * 2 + ["o.png", "keep.png", "out/{stem}.png", "out/{stem}_##.png", "-", "lut.spi1d",
               "self/o.png", "o.exr"]
STATS_OUTPUTS = ["o.json", "keep.json", "-", "out/{stem}.json", "scene.json", "lut.ocio",
                 "lut.spi1d", "m.obj", "self/o.json", "o.exr", "frames_#.json"]
FRAMES = ["0:1"] * 4 + ["0:2", "3:3", "-1:1", "0:3:2", "4294967295:4294967296", "-2147483648:-2147483648",
          "1e3:2000", "5:1", "0:1:0", "a:b", "2147483647:2147483647"]
SKIES = ["1", "0", "2,1,0.5", "1e30", "3e38", "-1", "nan"]
SKY_MAPS = ["sky.exr", "square-sky.exr", "big-sky.exr", "e10-sky.exr", "fifo.exr", "missing.exr"]
CONFIGS = ["lut.ocio", "fifo.ocio", "missing.ocio", "scene.json"]


def generate(rng, mpi):
    """One run: (argv, environment additions, stdin/stdout closing, signal plan, named outputs)."""
    kind = rng.choice(["render"] * 6 + ["color", "compare", "convert", "info"])
    env = {}
    if kind == "render":
        good = ["b.obj", "teapot.obj", "g.glb", "scene.json", "tri.stl", "{stem}.obj", "h#.obj"]
        inputs = [rng.choice(INPUTS if rng.random() < 0.4 else good)
                  for _ in range(rng.choice([1, 1, 1, 2, 3]))]
        # Most runs are coherent (a batch's outputs name {stem}, a sequence's a run of #), so
        # that they get past the command line; the rest are as wild as the lists.
        coherent = rng.random() < 0.7
        frames = rng.choice(FRAMES) if rng.random() < 0.4 else None
        def pick(choices, ext):
            if not coherent:
                return rng.choice(choices)
            name = "out/" + ("{stem}" if len(inputs) > 1 else rng.choice(["o", "{stem}", "o"]))
            return name + ("_###" if frames else "") + ext
        args = ["render"] + inputs + ["-o", pick(EXR_OUTPUTS, ".exr"), "--width", str(rng.choice([8, 16, 24]))]
        if rng.random() < 0.4: args += ["--png", pick(PNG_OUTPUTS, ".png")]
        if rng.random() < 0.4: args += ["--stats", pick(STATS_OUTPUTS, ".json")]
        if frames: args += ["--frames", frames, "--turntable", "4"]
        if rng.random() < 0.3: args += ["--sky", rng.choice(SKIES)]
        if rng.random() < 0.3: args += ["--sky-map", rng.choice(SKY_MAPS)]
        if rng.random() < 0.3: args += ["--config", rng.choice(CONFIGS)]
        if rng.random() < 0.2: args += ["--half"]
        if rng.random() < 0.1: args += ["--strict"]
        if rng.random() < 0.2: args += ["--integrator", rng.choice(["brute", "ratio", "adaptive"])]
        if rng.random() < 0.5: args += ["-q"]
    elif kind == "color":
        args = ["color", rng.choice(["old.exr", "keep.exr", "fifo.exr", "missing.exr", "sky.exr"]),
                rng.choice(["c.exr", "c.png", "keep.exr", "keep.png", "old.exr", "lut.spi1d", "self/c.png"])]
        args += rng.choice([["--display", "sRGB"], ["--to", "ACEScg"], ["--config", rng.choice(CONFIGS), "--display", "sRGB"]])
        if rng.random() < 0.3: args += ["--half"]
    elif kind == "compare":
        args = ["compare", rng.choice(["old.exr", "keep.exr", "sky.exr", "fifo.exr"]),
                rng.choice(["old.exr", "keep.exr", "missing.exr"])]
        if rng.random() < 0.5: args += ["--json"]
        if rng.random() < 0.3: args += ["--heatmap", rng.choice(["h.png", "keep.png", "old.exr", "-"])]
    elif kind == "convert":
        args = ["convert", rng.choice(["b.obj", "teapot.obj", "bad.stl", "tri.stl", "g.glb", "link.obj"]),
                rng.choice(["c.ply", "c.obj", "c.stl", "m.obj", "keep-link.exr", "b.obj", "self/c.off"])]
    else:
        args = ["info", rng.choice(INPUTS)] + (["--json"] if rng.random() < 0.5 else [])
    closed = rng.choice([None] * 8 + ["stdin", "stdout", "stderr"])
    if rng.random() < 0.12:
        env["PENUMBRA_TEST_WRITE_LIMIT"] = str(rng.choice([0, 100, 1000, 5000, 20000]))
    signal_at = rng.choice([None] * 7 + [0.05, 0.3, 1.0])
    sig = rng.choice([signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT])
    use_mpi = mpi and kind == "render" and rng.random() < 0.25
    return args, env, closed, (signal_at, sig), use_mpi


def snapshot(work):
    state = {}
    for root, dirs, files in os.walk(work):
        for f in files:
            p = os.path.join(root, f)
            rel = os.path.relpath(p, work)
            if os.path.islink(p):
                state[rel] = "l:" + os.readlink(p)
            elif os.path.isfile(p):
                state[rel] = hashlib.sha1(open(p, "rb").read()).hexdigest()
    return state


def named_outputs(args):
    """The output paths a run names (patterns left as they are)."""
    out = []
    for flag in ("-o", "--png", "--stats", "--heatmap"):
        if flag in args:
            out.append(args[args.index(flag) + 1])
    if args[0] in ("color", "convert"):
        out.append(args[2])
    return out


def is_image_output(args, path):
    """Whether `path` is where the run writes an image (not --stats named .exr)."""
    return ("-o" in args and args[args.index("-o") + 1] == path) or \
        (args[0] == "color" and args[2] == path)


def is_finite_exr(path):
    done = subprocess.run([BIN, "compare", path, path, "--fail", "0"], capture_output=True, text=True)
    return done.returncode == 0


def main():
    global BIN
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("binary")
    ap.add_argument("data")
    ap.add_argument("--runs", type=int, default=480)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--mpi", action="store_true", help="a quarter of the renders under mpirun -n 2")
    ap.add_argument("--keep", action="store_true", help="keep the scratch directory of a finding")
    o = ap.parse_args()
    BIN = os.path.abspath(o.binary)
    data = os.path.abspath(o.data)
    rng = random.Random(o.seed)
    os.environ["OCIO"] = ""
    os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    findings, counts = [], {}
    base = tempfile.mkdtemp(prefix="penumbra-hostile-")
    template = os.path.join(base, "template")
    os.makedirs(template)
    setup(template, data)
    start = time.time()
    for run in range(o.runs):
        args, env, closed, (signal_at, sig), use_mpi = generate(rng, o.mpi)
        work = os.path.join(base, "run")
        shutil.rmtree(work, ignore_errors=True)
        subprocess.run(["cp", "-a", template, work], check=True)  # FIFOs and hard links too
        before = snapshot(work)
        argv = ([("mpirun"), "-n", "2", "--oversubscribe"] if use_mpi else []) + [BIN] + args
        stdin = subprocess.DEVNULL
        kwargs = dict(cwd=work, env=dict(os.environ, **env), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        # Closing a standard stream: the child starts with it closed (pass_fds cannot close 0-2,
        # so a shell does it).
        if closed:
            redirect = {"stdin": "<&-", "stdout": ">&-", "stderr": "2>&-"}[closed]
            argv = ["sh", "-c", 'exec "$@" ' + redirect, "sh"] + argv
        # A reader at each FIFO output, as a pipeline would have (the run writes it directly).
        fifos = [os.path.join(work, p) for p in named_outputs(args) if os.path.normpath(p).startswith("fifo.")]
        readers = [threading.Thread(target=lambda f=f: open(f, "rb").read(), daemon=True) for f in fifos]
        for r in readers:
            r.start()
        proc = subprocess.Popen(argv, stdin=stdin, start_new_session=True, **kwargs)
        sent = False
        try:
            if signal_at is not None:
                try:
                    proc.wait(timeout=signal_at)
                except subprocess.TimeoutExpired:
                    proc.send_signal(sig)  # to mpirun itself under MPI, as a user would
                    sent = True
            out, err = proc.communicate(timeout=TIMEOUT)
            hung = False
        except subprocess.TimeoutExpired:
            proc.terminate()
            try:
                out, err = proc.communicate(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                out, err = proc.communicate()
            hung = True
        rc = proc.returncode
        for f in fifos:  # a reader still waiting for a writer that never came: let it go
            try:
                os.close(os.open(f, os.O_WRONLY | os.O_NONBLOCK))
            except OSError:
                pass
        after = snapshot(work)
        line = " ".join(("%s=%s " % kv for kv in env.items())) + ("mpirun -n 2 " if use_mpi else "") + \
            "penumbra " + " ".join(args) + (" (%s closed)" % closed if closed else "") + \
            (" (%s at %.2fs)" % (signal.Signals(sig).name, signal_at) if sent else "")
        problems = []
        outputs = named_outputs(args)
        # An output that is a FIFO without a reader is waited for, as a shell's `>` waits: not a
        # hang when SIGTERM then ends it with 130.
        waits_on_fifo = any(os.path.normpath(p).startswith("fifo.") for p in outputs)
        if hung and not (waits_on_fifo and (rc == 130 or use_mpi)):
            problems.append("hang (exit %d after SIGTERM)" % rc)
        elif hung:
            pass
        elif use_mpi and sent:
            pass  # the exit code is mpirun's own answer to the signal; the files still count
        elif sent and rc == -sig:
            pass  # the signal came before the handlers were installed (a slow start: sanitizers)
        elif rc < 0 or rc in (134, 139, 136) or (rc > 128 and not sent and rc != 130) or \
                (rc == 130 and not sent and not use_mpi):
            problems.append("crash or wrong exit %d" % rc)
        for rel, digest in before.items():
            now = after.get(rel)
            if now == digest:
                continue
            written = rc == 0 or (use_mpi and sent)  # mpirun's code after a signal says nothing
            if written and any(rel == os.path.normpath(p) for p in outputs) and now is not None and \
                    (rc == 0 or not rel.endswith(".exr") or is_finite_exr(os.path.join(work, rel))):
                continue  # an output it was asked to write, complete
            if written and rel in ("keep.exr", "keep-link.exr") and \
                    any(os.path.normpath(p) in ("keep.exr", "keep-link.exr") for p in outputs):
                continue  # the hard link's other name
            problems.append("lost file %s (%s)" % (rel, "removed" if now is None else "changed"))
        if rc == 0:
            for p in outputs:
                if p == "-" or "{stem}" in p or "#" in p:
                    continue
                full = os.path.join(work, p)
                if os.path.exists(full) and os.path.isfile(full) and os.path.getsize(full) == 0:
                    problems.append("false success: %s is empty" % p)
                elif not os.path.exists(full):
                    problems.append("false success: %s missing" % p)
                elif p.endswith(".exr") and is_image_output(args, p) and os.path.isfile(full) and \
                        not is_finite_exr(full):
                    problems.append("false success: %s holds NaN or Inf" % p)
        for rel in after:
            if "penumbra-tmp-" in rel or ".tmp-" in rel:
                problems.append("temporary left: %s" % rel)
        key = "ok" if not problems else "finding"
        counts[key] = counts.get(key, 0) + 1
        counts["exit %d" % rc] = counts.get("exit %d" % rc, 0) + 1
        if problems:
            findings.append(line)
            print("FINDING run %d: %s\n  %s\n  stderr: %s" % (run, line, "; ".join(problems),
                                                             err.decode(errors="replace")[:400].strip()))
            if o.keep:
                subprocess.run(["cp", "-a", work, os.path.join(base, "finding-%d" % run)])
    if not o.keep or not findings:
        shutil.rmtree(base, ignore_errors=True)
    print("hostile pass: %d runs in %.0f s, %d findings; exits: %s" % (
        o.runs, time.time() - start, len(findings),
        ", ".join("%s x%d" % (k, v) for k, v in sorted(counts.items()) if k.startswith("exit"))))
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())
