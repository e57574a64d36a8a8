#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <mutex>

#include "penumbra/error.h"
#include "penumbra/mesh_io.h"
#include "penumbra/scene_loader.h"
#include "penumbra/stopwatch.h"
#include "penumbra/text.h"

namespace penumbra {
namespace {

Scene load_bare_mesh(const std::string& path, const SceneLoadOptions& options) {
  MeshFileReport report;
  MeshReadOptions read_options;
  read_options.smoothing = options.smoothing;
  TriangleMesh mesh = read_mesh(path, read_options, &report);
  Stopwatch prepare;
  Scene scene = make_bare_mesh_scene(std::move(mesh), path, options);
  // A glTF's camera replaces the framed one (the rig's light and ground stay); its buffers are
  // inputs of the render as the file is.
  if (report.camera) {
    const Camera framed = scene.camera;
    scene.camera = *report.camera;
    scene.camera.width = framed.width;
    scene.camera.height =
        report.camera->width != Camera{}.width
            ? std::max(1, int(std::lround(framed.width * double(report.camera->height) /
                                          report.camera->width)))
            : framed.height;
  }
  scene.files.insert(scene.files.end(), report.files.begin(), report.files.end());
  scene.warnings.insert(scene.warnings.begin(), report.warnings.begin(), report.warnings.end());
  scene.load_times = report.times;
  scene.load_times.prepare += prepare.seconds();
  scene.source = path;
  return scene;
}

// The registry is built on first use, so static-library users never depend on static
// initialisation order for the built-in loaders.
struct Registry {
  std::mutex mutex;
  std::map<std::string, SceneLoader> loaders;
  std::map<std::string, ImageReader> image_readers;
  Registry() {
    loaders["json"] = load_json_scene;
    for (const std::string& ext : mesh_file_extensions()) loaders[ext] = load_bare_mesh;
    for (const std::string& ext : read_only_mesh_extensions()) loaders[ext] = load_bare_mesh;
  }
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

void register_scene_loader(const std::string& extension, SceneLoader loader) {
  const std::string ext = normalize_extension(extension);
  if (ext.empty() || !loader) throw Error("register_scene_loader: empty extension or loader");
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.loaders[ext] = std::move(loader);
}

void register_image_reader(const std::string& extension, ImageReader reader) {
  const std::string ext = normalize_extension(extension);
  if (ext.empty() || !reader) throw Error("register_image_reader: empty extension or reader");
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.image_readers[ext] = std::move(reader);
}

Image read_scene_image(const std::string& path) {
  const std::string ext = file_extension(path);
  ImageReader reader;
  {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    auto it = r.image_readers.find(ext);
    if (it == r.image_readers.end())
      throw InputError(
          path, "",
          r.image_readers.empty() ? std::string("no image reader is registered (a program links "
                                                "Penumbra::color and calls "
                                                "color::register_image_readers())")
                                  : "unknown image format '." + ext + "' (readable: " +
                                        [&] {
                                          std::vector<std::string> names;
                                          for (const auto& e : r.image_readers)
                                            names.push_back(e.first);
                                          return join(names);
                                        }() +
                                        ")");
    reader = it->second;
  }
  return reader(path);
}

std::vector<std::string> scene_loader_extensions() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> out;
  for (const auto& [ext, loader] : r.loaders) out.push_back(ext);
  return out;
}

Scene load_scene(const std::string& path, const SceneLoadOptions& options) {
  const std::string ext = file_extension(path);
  SceneLoader loader;
  {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    auto it = r.loaders.find(ext);
    if (it == r.loaders.end()) {
      std::vector<std::string> known;
      for (const auto& entry : r.loaders) known.push_back(entry.first);
      throw InputError(path, "",
                       "no scene loader for '." + ext + "' files (known: " + join(known) + ")");
    }
    loader = it->second;
  }
  Scene scene = loader(path, options);
  if (std::find(scene.files.begin(), scene.files.end(), path) == scene.files.end())
    scene.files.insert(scene.files.begin(), path);
  return scene;
}

}  // namespace penumbra
