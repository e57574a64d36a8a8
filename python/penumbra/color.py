"""Penumbra's colour stage: OpenColorIO transforms, EXR and display images.

    display = penumbra.color.transform(result.image, view="ACES 1.0 - SDR Video")
    penumbra.color.write_png("out.png", display)           # 8 bits, dithered
    penumbra.color.write_image("out.tif", display, bit_depth=16)
    penumbra.color.write_exr("out.exr", result.image, result.channels)

Images are float32 NumPy arrays, height x width x channels, R, G, B first. The config is
`config` when given, else $OCIO, else Penumbra's bundled one, as in `penumbra color`.
"""

import numpy as _np

from ._penumbra import _color

__all__ = ["transform", "write_exr", "read_exr", "write_png", "write_image", "read_image",
           "describe_config"]


def _pixels(image):
    # A RenderResult stands for its R, G, B, A.
    if hasattr(image, "channels") and hasattr(image, "image"):
        return image.image[:, :, :4]
    return image


def transform(image, *, display="", view="", config="", looks=(), exposure=0.0, input_space="",
              output_space="", inverse=False):
    """The image's R, G, B through an OCIO transform (its other channels as they are).

    From input_space (default: the config's scene_linear role) to a display and view (default:
    the config's), or to output_space; looks in order; exposure in stops, applied in
    scene-linear; inverse from the target back. Returns a new float32 array of the same shape.
    Raises InputError naming the config, and for an unknown display, view, space or look the
    choices there are.
    """
    out, _, _, _ = _color.transform(_np.asarray(_pixels(image), dtype=_np.float32), str(config),
                                    display, view, list(looks), float(exposure), input_space,
                                    output_space, inverse)
    return out


def write_exr(path, image, channels=None, *, half=False, compression="zip", attributes=None):
    """Writes `image` as an OpenEXR file, atomically: channels named by `channels` (default R,
    G, B and A for four), float32 or half. A RenderResult writes all its channels."""
    if hasattr(image, "channels") and hasattr(image, "image"):
        channels = image.channels if channels is None else channels
        image = image.image
    image = _np.asarray(image, dtype=_np.float32)
    if channels is None:
        count = image.shape[2] if image.ndim == 3 else 1
        channels = {1: ["Y"], 3: ["R", "G", "B"], 4: ["R", "G", "B", "A"]}.get(count)
        if channels is None:
            from . import InputError
            raise InputError(f"write_exr: name the {count} channels (channels=[...])")
    _color.write_exr(str(path), image, list(channels), half, compression, dict(attributes or {}))


def read_exr(path):
    """Reads an OpenEXR file's channels (its first part): (float32 H x W x C array, names)."""
    image, channels = _color.read_exr(str(path))
    return image, channels


def write_image(path, image, *, bit_depth=8, dither=True, alpha="flatten", srgb=True, text=None):
    """Writes a display image by its extension: .png (8 or 16 bits), .tif (8 or 16), .jpg (8),
    .hdr (Radiance RGBE, scene-linear: give it the linear image, not a transformed one).

    image: display-encoded pixels in [0, 1] (transform()'s), R, G, B (and A)
    dither: 8-bit values get a deterministic triangular dither (no contour steps)
    alpha: "flatten" (opaque: the pixels as they are) or "keep" (the fourth channel)
    srgb: the pixels are sRGB-encoded (a PNG is tagged so)
    """
    if alpha not in ("flatten", "keep"):
        from . import InputError
        raise InputError(f"alpha={alpha!r}: flatten or keep")
    _color.write_display_image(str(path), _np.asarray(_pixels(image), dtype=_np.float32),
                               int(bit_depth), bool(dither), alpha == "keep", bool(srgb),
                               dict(text or {}))


def write_png(path, image, *, bit_depth=8, dither=True, alpha="flatten", srgb=True, text=None):
    """Writes a PNG (8 or 16 bits) of display-encoded pixels; see write_image."""
    if not str(path).lower().endswith(".png"):
        from . import InputError
        raise InputError(f"{path}: write_png writes a PNG: the name must end in .png")
    write_image(path, image, bit_depth=bit_depth, dither=dither, alpha=alpha, srgb=srgb,
                text=text)


def read_image(path):
    """Reads a display image (PNG, TIFF, JPEG, HDR) as float32 H x W x C: what it stores, in
    [0, 1] for the integer formats, linear for HDR."""
    return _color.read_display_image(str(path))


def describe_config(config=""):
    """The config's displays (and their views), colour spaces and looks, as a dict."""
    return _color.describe_config(str(config))
