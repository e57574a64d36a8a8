"""Penumbra: adaptive soft shadows from linear and area lights, from Python.

    import penumbra
    scene = penumbra.load_scene("data/scenes/default.json")
    result = penumbra.render(scene, width=400)
    print(result.image.shape, result.channels, result.stats["visibility_tests"])
    display = penumbra.color.transform(result.image)   # the bundled config's sRGB view
    penumbra.color.write_png("out.png", display)
    penumbra.color.write_exr("out.exr", result.image, result.channels)

A scene's meshes, lights, materials and camera are edited in place; a mesh's arrays are NumPy
views of its memory. Errors a user can cause raise InputError; Ctrl-C and a CancelToken stop a
render.
"""

import difflib as _difflib
import json as _json
import os as _os
import warnings as _warnings

from . import _layout

# Installed: the helper program, the OpenImageIO module and the bundled data are found relative
# to the package, wherever the prefix was moved (an explicit setting wins).
if _layout.PREFIX is not None:
    _prefix = _os.path.normpath(_os.path.join(_os.path.dirname(__file__), _layout.PREFIX))
    for _variable, _relative in (("PENUMBRA_MESH_READER", _layout.MESH_READER),
                                 ("PENUMBRA_MODULE_DIR", _layout.MODULE_DIR),
                                 ("PENUMBRA_DATA_DIR", _layout.DATA_DIR)):
        if _os.path.exists(_os.path.join(_prefix, _relative)):
            _os.environ.setdefault(_variable, _os.path.join(_prefix, _relative))

from . import _penumbra  # noqa: E402
from ._items import Items as _Items
from ._penumbra import (
    Camera,
    CancelledError,
    CancelToken,
    Error,
    InputError,
    LinearLight,
    Material,
    Mesh,
    PolygonLight,
    RectLight,
    Scene,
    SceneMesh,
    integrator_names,
    integrator_parameters,
    read_mesh,
    render_settings,
    write_mesh,
)
from . import color

__version__ = _penumbra.__version__
__all__ = [
    "Camera", "CancelledError", "CancelToken", "Error", "InputError", "LinearLight", "Material",
    "Mesh", "PolygonLight", "RectLight", "RenderResult", "RenderWarning", "Scene", "SceneMesh",
    "color", "integrator_names", "integrator_parameters", "load_scene", "read_mesh", "render",
    "render_settings", "write_mesh",
]


class RenderWarning(UserWarning):
    """What a render or its scene left out or ignored (the same lines as stats["warnings"])."""


# A scene's lists, as list-like views (penumbra/_items.py).
Scene.meshes = property(lambda self: _Items(self, "mesh"),
                        doc="The meshes (SceneMesh): index, iterate, assign, append, delete.")
Scene.lights = property(lambda self: _Items(self, "light"),
                        doc="The lights (RectLight, LinearLight, PolygonLight).")
Scene.materials = property(lambda self: _Items(self, "material"),
                           doc="The materials (Material); a mesh names one by its index.")


def load_scene(path, *, default_light="rect", light_from="camera", up="y", orbit=None, fov=None,
               fit=None, distance=None, sky=None, sky_map="", smooth_angle=None, flat=False):
    """Loads a scene file (JSON) or a bare mesh (OBJ, PLY, OFF, STL, OM, glTF) as a Scene.

    A bare mesh gets the command line's rig: a camera framing it, a ground, a key light and a
    dim sky. The options are `penumbra render`'s:
      default_light: "rect" or "linear" (bare meshes)
      light_from:    "camera" (the light turns with an orbit) or "fixed" (bare meshes)
      up:            "x", "y", "z", "-x", "-y", "-z" (bare meshes; any case)
      orbit:         (azimuth, elevation) in degrees: frames the camera on the scene
      fov, fit, distance: vertical field of view in degrees, margin, distance from the centre
      sky:           a radiance (one number or r, g, b); sky_map: a latitude-longitude image
      smooth_angle, flat: how meshes without normals of their own are smoothed
    Raises InputError naming the file and the element that is wrong.
    """
    if isinstance(sky, (int, float)):
        sky = (float(sky),) * 3
    if orbit is not None:
        orbit = tuple(orbit)
    return _penumbra._load_scene(str(path), default_light, light_from, up, orbit, fov, fit,
                                 distance, sky, str(sky_map), smooth_angle, flat)


class RenderResult:
    """A render's image and statistics.

    image:    float32 NumPy array, height x width x channels, scene-linear Rec.709
    channels: the channels' names: R, G, B, A, visibility.tests, visibility.fraction,
              visibility.noise
    stats:    the statistics as a dict, as `penumbra render --stats` writes them
    """

    __slots__ = ("image", "channels", "stats")

    def __init__(self, image, channels, stats):
        self.image = image
        self.channels = channels
        self.stats = stats

    def channel(self, name):
        """The channel `name` as a height x width view of `image`."""
        try:
            return self.image[:, :, self.channels.index(name)]
        except ValueError:
            raise KeyError(f"no channel {name!r} (channels: {', '.join(self.channels)})") from None

    @property
    def rgba(self):
        """R, G, B, A: the colour channels, a height x width x 4 view."""
        return self.image[:, :, :4]

    def __repr__(self):
        h, w, c = self.image.shape
        return (f"<penumbra.RenderResult {w}x{h}, {c} channels, "
                f"{self.stats['visibility_tests_per_pixel']:.2f} visibility tests/pixel>")


def _check_keys(integrator, parameters):
    known = {s["key"] for s in render_settings()} | {"seed", "target_error", "budget"}
    for name in integrator_names():
        known.update(p["key"] for p in integrator_parameters(name))
    for key in parameters:
        if key not in known:
            close = _difflib.get_close_matches(key, sorted(known), n=1)
            hint = f" (did you mean {close[0]}?)" if close else ""
            raise InputError(f"render(): unknown parameter {key!r}{hint}")


def render(scene, integrator="adaptive", *, progress=None, status=None, cancel=None,
           **parameters):
    """Renders `scene`; returns a RenderResult.

    integrator: "adaptive" (the default), "brute" or "ratio"
    parameters: the render's own (width, height, pixel_samples, threads, tile_size, seed,
                reflection_depth, terminator_offset, bvh_quality, target_error, budget) and the
                integrator's (integrator_parameters(integrator): split_tolerance=..., ...),
                as `penumbra render` takes them, with underscores
    progress:   called with (tiles done, tiles total) from this thread as the render goes
    status:     called with each line the quality pilot says (a goal's trials)
    cancel:     a CancelToken; its cancel() from any thread stops the render
                (CancelledError). Ctrl-C stops it too (KeyboardInterrupt).
    The scene may not be edited while it renders. Raises InputError for a bad parameter or
    scene; what the render ignored is warned (RenderWarning) and listed in stats["warnings"].
    """
    if integrator in integrator_names():
        _check_keys(integrator, parameters)
    image, channels, stats = _penumbra._render(scene, integrator, parameters, progress, status,
                                               cancel)
    stats = _json.loads(stats)
    for line in stats["warnings"]:
        _warnings.warn(line, RenderWarning, stacklevel=2)
    return RenderResult(image, channels, stats)
