"""The Python module against the command line and against itself.

Run by ctest (test `python`): PYTHONPATH holds the build's package, PENUMBRA_CLI the `penumbra`
program, PENUMBRA_DATA the source's data/ folder.
"""

import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import unittest
import warnings

import numpy as np

import penumbra

CLI = os.environ["PENUMBRA_CLI"]
DATA = os.environ["PENUMBRA_DATA"]
DEFAULT = os.path.join(DATA, "scenes", "default.json")


def channels_of(image, names, wanted):
    """The channels `wanted` of an H x W x C image whose channels are `names`, in that order."""
    return np.stack([image[:, :, names.index(n)] for n in wanted], axis=2)


def cli(*args):
    subprocess.run([CLI, *args], check=True, stdout=subprocess.DEVNULL)


def ground_and_box():
    """A ground quad and a box above it, as NumPy arrays (positions, indices): each face with
    vertices of its own, so that every normal is along an axis (exact through any reader)."""
    quads = [[(-4, 0, -4), (-4, 0, 4), (4, 0, 4), (4, 0, -4)]]  # facing +y
    lo, hi = np.array([-1, 0.5, -1]), np.array([1, 2.5, 1])
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        for side, sign in ((lo, -1), (hi, 1)):
            corners = []
            for a, b in ((0, 0), (1, 0), (1, 1), (0, 1)):
                p = side.copy()
                p[u] = (lo, hi)[a][u]
                p[v] = (lo, hi)[b][v]
                corners.append(p)
            quads.append(corners if sign > 0 else corners[::-1])
    positions = np.array([p for q in quads for p in q], np.float32)
    indices = np.array([[4 * i + j for j in t] for i in range(len(quads)) for t in ((0, 1, 2), (0, 2, 3))],
                       np.uint32)
    return positions, indices


class Tmp(unittest.TestCase):
    def setUp(self):
        self._dir = tempfile.TemporaryDirectory()
        self.tmp = self._dir.name

    def tearDown(self):
        self._dir.cleanup()

    def path(self, name):
        return os.path.join(self.tmp, name)


class RenderMatchesTheCommandLine(Tmp):
    def test_default_scene_equals_the_cli_exr(self):
        exr = self.path("d.exr")
        cli("render", DEFAULT, "-o", exr, "--width", "160", "--stats", self.path("d.json"), "-q")
        result = penumbra.render(penumbra.load_scene(DEFAULT), width=160)
        self.assertEqual(result.image.shape, (120, 160, 7))
        self.assertEqual(result.image.dtype, np.float32)
        image, names = penumbra.color.read_exr(exr)
        self.assertEqual(sorted(names), sorted(result.channels))
        np.testing.assert_array_equal(channels_of(image, names, result.channels), result.image)
        with open(self.path("d.json")) as f:
            stats = json.load(f)
        self.assertEqual(set(stats), set(result.stats))
        self.assertEqual(stats["visibility_tests"], result.stats["visibility_tests"])
        self.assertGreater(result.stats["visibility_tests"], 0)

    def test_numpy_scene_equals_the_cli_render_of_its_files(self):
        positions, indices = ground_and_box()
        mesh = penumbra.Mesh(positions, indices)
        self.assertEqual(mesh.positions.shape, (28, 3))
        self.assertEqual(mesh.normals.shape, (28, 3))  # computed
        self.assertEqual(np.abs(mesh.normals).max(axis=1).min(), 1)  # along the axes
        scene = penumbra.Scene()
        glossy = penumbra.Material(name="grey", albedo=(0.6, 0.6, 0.6), specular=0.04,
                                   roughness=0.3)
        self.assertAlmostEqual(glossy.roughness, 0.3, places=6)
        self.assertEqual(glossy.metallic, 0)
        lamp_scene = penumbra.Scene()
        glow = lamp_scene.add_material(penumbra.Material(name="glow", emission=(4, 4, 4)))
        lamp_scene.add_mesh(mesh, material=glow, name="lamp")
        self.assertEqual(lamp_scene.add_emissive_lights(), len(indices))
        grey = scene.add_material(glossy)
        scene.add_mesh(mesh, material=grey, name="box")
        light = penumbra.RectLight((-1, 5, -1), (2, 0, 0), (0, 0, 2), radiance=(8, 8, 8))
        self.assertEqual(light.normal, (0, -1, 0))  # cross(edge_u, edge_v): it faces down
        scene.add_light(light)
        scene.camera = penumbra.Camera(position=(6, 5, 8), look_at=(0, 1, 0), fov=40, width=96,
                                       height=72)
        ours = penumbra.render(scene, pixel_samples=4, split_tolerance=0.1)

        # The same scene as files, for the command line.
        penumbra.write_mesh(mesh, self.path("box.obj"))
        with open(self.path("scene.json"), "w") as f:
            json.dump({"camera": {"position": [6, 5, 8], "look_at": [0, 1, 0], "fov": 40,
                                  "resolution": [96, 72]},
                       "materials": {"grey": {"albedo": [0.6, 0.6, 0.6], "specular": 0.04,
                                              "roughness": 0.3}},
                       "meshes": [{"file": "box.obj", "material": "grey"}],
                       "lights": [{"type": "rect", "corner": [-1, 5, -1], "edge_u": [2, 0, 0],
                                   "edge_v": [0, 0, 2], "radiance": [8, 8, 8]}]}, f)
        cli("render", self.path("scene.json"), "-o", self.path("c.exr"), "--pixel-samples", "4",
            "--split-tolerance", "0.1", "-q")
        image, names = penumbra.color.read_exr(self.path("c.exr"))
        np.testing.assert_array_equal(channels_of(image, names, ours.channels), ours.image)
        self.assertGreater(ours.channel("A").min(), -1)  # a view by name
        self.assertGreater(ours.channel("R").max(), 0.05)

    def test_the_same_image_on_any_thread_count(self):
        scene = penumbra.load_scene(DEFAULT)
        one = penumbra.render(scene, width=96, threads=1)
        two = penumbra.render(scene, width=96, threads=2, tile_size=8)
        np.testing.assert_array_equal(one.image, two.image)


class Errors(Tmp):
    def test_a_missing_file_names_it(self):
        with self.assertRaises(penumbra.InputError) as e:
            penumbra.load_scene(self.path("nothing.json"))
        self.assertIn("nothing.json", str(e.exception))
        self.assertIsInstance(e.exception, ValueError)

    def test_a_bad_scene_file_names_the_element(self):
        with open(self.path("bad.json"), "w") as f:
            f.write('{"camera": {"fov": "wide"}}')
        with self.assertRaises(penumbra.InputError) as e:
            penumbra.load_scene(self.path("bad.json"))
        self.assertIn("bad.json", str(e.exception))
        self.assertIn("fov", str(e.exception))

    def test_a_misspelt_parameter_gets_a_suggestion(self):
        scene = penumbra.load_scene(DEFAULT)
        with self.assertRaisesRegex(penumbra.InputError, "did you mean split_tolerance"):
            penumbra.render(scene, split_tolerence=0.1)
        with self.assertRaisesRegex(penumbra.InputError, "split_tolerance="):
            penumbra.render(scene, split_tolerance=-3)
        with self.assertRaisesRegex(penumbra.InputError, "unknown integrator"):
            penumbra.render(scene, integrator="photon")

    def test_render_settings_come_from_the_table(self):
        settings = {s["key"]: s for s in penumbra.render_settings()}
        for key in ("width", "height", "pixel_samples", "threads", "tile_size",
                    "reflection_depth", "terminator_offset", "bvh_quality"):
            self.assertIn(key, settings)
        self.assertEqual(settings["pixel_samples"]["kind"], "integer")
        self.assertEqual(settings["bvh_quality"]["choices"], ["auto", "low", "medium", "high"])
        scene = penumbra.load_scene(DEFAULT)
        with self.assertRaisesRegex(penumbra.InputError, "did you mean pixel_samples"):
            penumbra.render(scene, pixel_sample=4)
        with self.assertRaisesRegex(penumbra.InputError, "pixel_samples=.*out of range"):
            penumbra.render(scene, pixel_samples=0)
        with self.assertRaisesRegex(penumbra.InputError, "bvh_quality=.*best"):
            penumbra.render(scene, bvh_quality="best")

    def test_a_bad_mesh_is_refused(self):
        positions, indices = ground_and_box()
        with self.assertRaisesRegex(penumbra.InputError, "vertex 100 of 28"):
            penumbra.Mesh(positions, indices + 100)
        with self.assertRaisesRegex(penumbra.InputError, r"shape \(n, 3\)"):
            penumbra.Mesh(positions[:, :2], indices)
        bad = positions.copy()
        bad[3, 1] = np.nan
        with self.assertRaises(penumbra.InputError):
            penumbra.Mesh(bad, indices)

    def test_an_edit_render_would_refuse_raises(self):
        scene = penumbra.load_scene(DEFAULT)
        scene.meshes[1].material = 99
        with self.assertRaisesRegex(penumbra.InputError, "material index 99"):
            penumbra.render(scene, width=32)
        scene.meshes[1].material = 1
        scene.meshes[1].colors = np.ones((5, 3), np.float32)  # not one per vertex
        with self.assertRaisesRegex(penumbra.InputError, "one to one"):
            penumbra.render(scene, width=32)


class Cancel(unittest.TestCase):
    def test_a_cancel_from_another_thread_stops_the_render(self):
        scene = penumbra.load_scene(DEFAULT)
        token = penumbra.CancelToken()
        seen = []

        def progress(done, total):
            seen.append((done, total))
            if len(seen) == 1:  # the render has started: cancel it from elsewhere
                threading.Thread(target=token.cancel).start()

        with self.assertRaises(penumbra.CancelledError):
            penumbra.render(scene, integrator="brute", light_samples=4096, width=800,
                            progress=progress, cancel=token)
        self.assertTrue(token.cancelled)
        self.assertLess(seen[-1][0], seen[-1][1])  # it ended before its last tile
        token.reset()
        self.assertEqual(penumbra.render(scene, width=16, cancel=token).image.shape[1], 16)

    def test_an_exception_in_the_callback_cancels_and_propagates(self):
        def progress(done, total):
            raise RuntimeError("stop here")

        with self.assertRaisesRegex(RuntimeError, "stop here"):
            penumbra.render(penumbra.load_scene(DEFAULT), integrator="brute",
                            light_samples=4096, progress=progress)

    def test_ctrl_c_interrupts_the_render(self):
        child = subprocess.Popen(
            [sys.executable, "-c", f"""
import sys, penumbra
scene = penumbra.load_scene({DEFAULT!r})
started = False
def progress(done, total):
    global started
    if not started: print("started", flush=True)
    started = True
try:
    penumbra.render(scene, integrator="brute", light_samples=4096, progress=progress)
    print("finished")
except KeyboardInterrupt:
    print("interrupted")
"""], stdout=subprocess.PIPE, text=True)
        self.assertEqual(child.stdout.readline().strip(), "started")
        child.send_signal(signal.SIGINT)
        out, _ = child.communicate(timeout=60)
        self.assertEqual(out.strip(), "interrupted")
        self.assertEqual(child.returncode, 0)


class Progress(unittest.TestCase):
    def test_progress_reaches_the_total(self):
        seen = []
        penumbra.render(penumbra.load_scene(DEFAULT), width=64,
                        progress=lambda d, t: seen.append((d, t)))
        self.assertTrue(seen)
        self.assertEqual(seen[-1][0], seen[-1][1])
        self.assertEqual([d for d, _ in seen], sorted(d for d, _ in seen))

    def test_a_goal_reports_its_pilot(self):
        lines = []
        r = penumbra.render(penumbra.load_scene(DEFAULT), width=128, budget=4,
                            status=lines.append)
        self.assertEqual(r.stats["pilot"]["goal"], "budget")
        self.assertTrue(lines)


class Editing(Tmp):
    def test_mesh_arrays_are_views(self):
        positions, indices = ground_and_box()
        mesh = penumbra.Mesh(positions, indices)
        view = mesh.positions
        view[:, 1] += 10  # edits the mesh itself
        self.assertAlmostEqual(mesh.bounds[0][1], 10)
        self.assertFalse(view.flags.owndata)
        mesh.positions = positions[:4]  # a new length: the old view keeps its values
        self.assertEqual(mesh.vertex_count, 4)
        self.assertAlmostEqual(float(view[27, 1]), 12.5)
        self.assertEqual(mesh.indices.dtype, np.uint32)

    def test_scene_edits_change_the_render(self):
        scene = penumbra.load_scene(DEFAULT)
        before = penumbra.render(scene, width=64, pixel_samples=1)
        radiance = scene.lights[0].radiance
        scene.lights[0].radiance = tuple(2 * v for v in radiance)
        self.assertIsInstance(scene.lights[0], penumbra.RectLight)
        self.assertEqual(scene.lights[0].radiance, tuple(np.float32(2 * v) for v in radiance))
        brighter = penumbra.render(scene, width=64, pixel_samples=1)
        self.assertGreater(brighter.rgba[..., :3].mean(), 1.3 * before.rgba[..., :3].mean())
        scene.materials[1].albedo = (0.1, 0.1, 0.1)
        scene.camera.width, scene.camera.height = 40, 30
        self.assertEqual(penumbra.render(scene).image.shape[:2], (30, 40))
        self.assertEqual(penumbra.render(scene, height=60).image.shape[:2], (60, 80))

    def test_views_outlive_the_mesh_they_came_from(self):
        scene = penumbra.load_scene(DEFAULT)
        bunny = scene.meshes[1]
        view = bunny.positions
        expected = view.copy()
        del scene.meshes[0]  # the bunny moves up a place, its arrays where they were
        self.assertEqual(len(scene.meshes), 2)
        np.testing.assert_array_equal(scene.meshes[0].positions, expected)
        for _ in range(3):
            scene.meshes.append(penumbra.SceneMesh(penumbra.Mesh(*ground_and_box())))
        del scene.meshes[0]
        np.testing.assert_array_equal(view, expected)  # still readable after removal
        with self.assertRaises(IndexError):
            scene.meshes[10]

    def test_read_and_write_meshes(self):
        mesh = penumbra.read_mesh(os.path.join(DATA, "meshes", "bunny.obj"))
        self.assertGreater(mesh.triangle_count, 1000)
        penumbra.write_mesh(mesh, self.path("b.ply"))
        again = penumbra.read_mesh(self.path("b.ply"))
        np.testing.assert_array_equal(again.indices, mesh.indices)
        np.testing.assert_allclose(again.positions, mesh.positions, rtol=1e-6)
        with self.assertRaises(penumbra.InputError):
            penumbra.read_mesh(self.path("none.obj"))


class Color(Tmp):
    def setUp(self):
        super().setUp()
        self.result = penumbra.render(penumbra.load_scene(DEFAULT), width=96)

    def test_the_png_equals_the_cli_png(self):
        cli("render", DEFAULT, "-o", self.path("c.exr"), "--png", self.path("c.png"),
            "--width", "96", "--exposure", "0", "-q")
        penumbra.color.write_png(self.path("p.png"), penumbra.color.transform(self.result))
        ours = penumbra.color.read_image(self.path("p.png"))
        theirs = penumbra.color.read_image(self.path("c.png"))
        np.testing.assert_array_equal(ours, theirs)

    def test_a_view_and_a_bad_view(self):
        aces = penumbra.color.transform(self.result.image, view="ACES 1.0 - SDR Video")
        srgb = penumbra.color.transform(self.result.image)
        self.assertEqual(aces.shape, self.result.image.shape)
        self.assertGreater(np.abs(aces[..., :3] - srgb[..., :3]).max(), 0.01)
        np.testing.assert_array_equal(aces[..., 3:], self.result.image[..., 3:])
        with self.assertRaisesRegex(penumbra.InputError, "view"):
            penumbra.color.transform(self.result.image, view="No Such View")

    def test_round_trips(self):
        penumbra.color.write_exr(self.path("r.exr"), self.result)
        image, names = penumbra.color.read_exr(self.path("r.exr"))
        np.testing.assert_array_equal(channels_of(image, names, self.result.channels),
                                      self.result.image)
        display = penumbra.color.transform(self.result)
        for name, bits, tolerance in (("a.png", 16, 0.5 / 65535), ("a.tif", 16, 0.5 / 65535),
                                      ("a.tif", 8, 0.5 / 255), ("a.png", 8, 0.5 / 255)):
            penumbra.color.write_image(self.path(name), display, bit_depth=bits, dither=False)
            back = penumbra.color.read_image(self.path(name))
            self.assertLessEqual(np.abs(back - np.clip(display[..., :3], 0, 1)).max(),
                                 tolerance + 1e-6, name)
        # JPEG is lossy: close on average, edges ringing a little.
        penumbra.color.write_image(self.path("a.jpg"), display)
        error = np.abs(penumbra.color.read_image(self.path("a.jpg")) - display[..., :3])
        self.assertLess(error.mean(), 0.01)
        self.assertLess(error.max(), 0.3)
        penumbra.color.write_image(self.path("a.hdr"), self.result)  # linear, RGBE
        back = penumbra.color.read_image(self.path("a.hdr"))
        # RGBE: an 8-bit mantissa shared by the pixel's three channels.
        rgb = self.result.image[..., :3]
        self.assertTrue((np.abs(back - rgb) <= rgb.max(axis=2, keepdims=True) / 100 + 1e-6).all())
        with self.assertRaisesRegex(penumbra.InputError, "JPEG"):
            penumbra.color.write_image(self.path("b.jpg"), display, bit_depth=16)


class Documentation(unittest.TestCase):
    def test_help_reads(self):
        for thing in (penumbra, penumbra.render, penumbra.load_scene, penumbra.Mesh,
                      penumbra.Scene, penumbra.color.transform, penumbra.color.write_png,
                      penumbra.CancelToken, penumbra.read_mesh):
            self.assertTrue(thing.__doc__ and len(thing.__doc__) > 40, thing)

    def test_stubs_name_what_the_module_has(self):
        with open(os.path.join(os.path.dirname(penumbra.__file__), "__init__.pyi")) as f:
            stub = f.read()
        for name in penumbra.__all__:
            if name != "color":
                self.assertRegex(stub, rf"(class|def) {name}\b", name)


if __name__ == "__main__":
    unittest.main()
