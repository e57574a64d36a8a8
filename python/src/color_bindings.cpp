// penumbra._color: OCIO transforms of NumPy images, EXR and display images in and out. Images
// cross as H x W x C float32 arrays, channels interleaved; penumbra.Image's planes are made
// from them here.

#include <pybind11/stl.h>

#include <cstring>

#include "array_views.h"
#include "bindings.h"
#include "penumbra/atomic_file.h"
#include "penumbra/color/display_image.h"
#include "penumbra/color/image_io.h"
#include "penumbra/color/output_transform.h"
#include "penumbra/error.h"
#include "penumbra/version.h"

namespace penumbra::python {
namespace {

using Pixels = py::array_t<float, py::array::c_style | py::array::forcecast>;

// An H x W x C array (H x W: one channel). Throws InputError naming `what`.
Pixels pixels_of(const py::object& array, const char* what, size_t min_channels = 1) {
  Pixels a = Pixels::ensure(array);
  if (!a) throw InputError(std::string(what) + ": not an array of numbers");
  if (a.ndim() == 2) a = a.reshape({a.shape(0), a.shape(1), py::ssize_t(1)});
  if (a.ndim() != 3)
    throw InputError(std::string(what) +
                     ": an array of shape (height, width, channels) is "
                     "needed, not one of " +
                     std::to_string(a.ndim()) + " dimensions");
  if (size_t(a.shape(2)) < min_channels)
    throw InputError(std::string(what) + ": " + std::to_string(min_channels) +
                     " channels (R, G, B) at least are needed, not " + std::to_string(a.shape(2)));
  if (a.shape(0) < 1 || a.shape(1) < 1) throw InputError(std::string(what) + ": no pixels");
  return a;
}

Image image_of(const Pixels& a, const std::vector<std::string>& names) {
  const size_t channels = size_t(a.shape(2));
  if (names.size() != channels)
    throw InputError("channels: " + std::to_string(names.size()) + " names for " +
                     std::to_string(channels) + " channels");
  Image image(int(a.shape(1)), int(a.shape(0)));
  const float* src = a.data();
  const size_t pixels = image.pixel_count();
  for (size_t c = 0; c < channels; ++c) {
    if (image.find(names[c])) throw InputError("channels: '" + names[c] + "' given twice");
    std::vector<float>& values = image.add_channel(names[c]).values;
    for (size_t i = 0; i < pixels; ++i) values[i] = src[i * channels + c];
  }
  return image;
}

py::tuple transform(const py::object& array, const color::OutputTransformParams& params) {
  const Pixels in = pixels_of(array, "image", 3);
  Pixels out(std::vector<py::ssize_t>{in.shape(0), in.shape(1), in.shape(2)});
  std::memcpy(out.mutable_data(), in.data(), size_t(in.size()) * sizeof(float));
  const color::OutputTransform display(params);
  const size_t channels = size_t(in.shape(2)), pixels = size_t(in.shape(0) * in.shape(1));
  float* values = out.mutable_data();
  {
    py::gil_scoped_release unlocked;
    if (channels == 3) {
      display.apply_rgb(values, pixels);
    } else {  // R, G, B out of the interleaved pixels and back
      std::vector<float> rgb(pixels * 3);
      for (size_t i = 0; i < pixels; ++i)
        for (size_t c = 0; c < 3; ++c) rgb[i * 3 + c] = values[i * channels + c];
      display.apply_rgb(rgb.data(), pixels);
      for (size_t i = 0; i < pixels; ++i)
        for (size_t c = 0; c < 3; ++c) values[i * channels + c] = rgb[i * 3 + c];
    }
  }
  return py::make_tuple(out, display.description(), display.display(), display.view());
}

void write_display_image(const std::string& path, const py::object& array, int bit_depth,
                         bool dither, bool keep_alpha, bool srgb,
                         const std::map<std::string, std::string>& text) {
  const std::optional<color::DisplayFormat> format = color::display_format_of(path);
  if (!format)
    throw InputError(
        path, "", std::string("not a display image name (") + color::display_format_list() + ")");
  if (!color::is_scene_linear(*format) && !color::holds_bit_depth(*format, bit_depth))
    throw InputError(path, "",
                     std::string(color::display_format_name(*format)) + " holds " +
                         color::bit_depths_text(*format) + ", not " + std::to_string(bit_depth));
  const Pixels a = pixels_of(array, "image", 3);
  color::DisplayPixels pixels;
  pixels.width = int(a.shape(1));
  pixels.height = int(a.shape(0));
  const size_t channels = size_t(a.shape(2)), count = size_t(pixels.width) * pixels.height;
  pixels.alpha = keep_alpha && channels >= 4;
  const size_t kept = pixels.alpha ? 4 : 3;
  pixels.values.resize(count * kept);
  for (size_t i = 0; i < count; ++i)
    for (size_t c = 0; c < kept; ++c) pixels.values[i * kept + c] = a.data()[i * channels + c];
  color::DisplayImageOptions options;
  options.bit_depth = bit_depth;
  options.dither = dither;
  options.srgb = srgb && !color::is_scene_linear(*format);
  options.text = text;
  options.text.emplace("Software", std::string("penumbra ") + PENUMBRA_VERSION_STRING);
  py::gil_scoped_release unlocked;
  write_file_atomically(path, color::encode_display_image(*format, pixels, options));
}

}  // namespace

void bind_color(py::module_& m) {
  py::module_ c = m.def_submodule("_color", "The colour stage's functions (penumbra.color).");
  c.def(
      "transform",
      [](const py::object& image, const std::string& config, const std::string& display,
         const std::string& view, const std::vector<std::string>& looks, double exposure,
         const std::string& input_space, const std::string& output_space, bool inverse) {
        color::OutputTransformParams p;
        p.config = config;
        p.display = display;
        p.view = view;
        p.looks = looks;
        p.exposure = exposure;
        p.input_space = input_space;
        p.output_space = output_space;
        p.inverse = inverse;
        return transform(image, p);  // OutputTransform checks the exposure and the names
      },
      py::arg("image"), py::arg("config"), py::arg("display"), py::arg("view"), py::arg("looks"),
      py::arg("exposure"), py::arg("input_space"), py::arg("output_space"), py::arg("inverse"));
  c.def(
      "write_exr",
      [](const std::string& path, const py::object& array, const std::vector<std::string>& names,
         bool half, const std::string& compression,
         const std::map<std::string, std::string>& attributes) {
        const std::optional<color::ExrCompression> how = color::exr_compression_named(compression);
        if (!how) throw InputError("compression='" + compression + "': not an EXR compression");
        Image image = image_of(pixels_of(array, "image"), names);
        color::ExrMetadata meta;
        meta.strings = attributes;
        meta.strings.emplace("software", std::string("penumbra ") + PENUMBRA_VERSION_STRING);
        meta.compression = *how;
        py::gil_scoped_release unlocked;
        if (half) color::clamp_for_half(image);
        write_file_atomically(
            path,
            color::encode_exr(
                image, half ? color::ExrPixelType::half : color::ExrPixelType::float32, meta));
      },
      py::arg("path"), py::arg("image"), py::arg("channels"), py::arg("half"),
      py::arg("compression"), py::arg("attributes"));
  c.def(
      "read_exr",
      [](const std::string& path) {
        Image image;
        {
          py::gil_scoped_release unlocked;
          image = color::read_exr(path);
        }
        return array_of_image(image);
      },
      py::arg("path"));
  c.def("write_display_image", &write_display_image, py::arg("path"), py::arg("image"),
        py::arg("bit_depth"), py::arg("dither"), py::arg("keep_alpha"), py::arg("srgb"),
        py::arg("text"));
  c.def(
      "read_display_image",
      [](const std::string& path) {
        color::DisplayPixels p;
        {
          py::gil_scoped_release unlocked;
          p = color::read_display_image(path);
        }
        const py::ssize_t channels = p.alpha ? 4 : 3;
        py::array_t<float> out({py::ssize_t(p.height), py::ssize_t(p.width), channels});
        std::memcpy(out.mutable_data(), p.values.data(), p.values.size() * sizeof(float));
        return out;
      },
      py::arg("path"));
  c.def(
      "describe_config",
      [](const std::string& config) {
        const color::ConfigSummary s = color::describe_config(config);
        py::dict d;
        d["path"] = s.path;
        d["default_display"] = s.default_display;
        py::dict displays;
        for (const auto& disp : s.displays) displays[py::str(disp.name)] = disp.views;
        d["displays"] = displays;
        py::list spaces;
        for (const auto& cs : s.color_spaces) spaces.append(cs.name);
        d["color_spaces"] = spaces;
        py::list looks;
        for (const auto& l : s.looks) looks.append(l.name);
        d["looks"] = looks;
        return d;
      },
      py::arg("config"));
}

}  // namespace penumbra::python
