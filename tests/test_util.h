#pragma once
// Helpers shared by the tests: a scratch directory per test, paths into data/, a render's
// parameter as used.

#include <filesystem>
#include <random>
#include <string>

#include "penumbra/parameters.h"
#include "penumbra/render.h"

namespace penumbra::test {

inline std::string data_path(const std::string& relative) {
  return std::string(PENUMBRA_TEST_DATA_DIR) + "/" + relative;
}

/// A fresh directory, removed with its contents when the object goes.
class ScratchDir {
 public:
  ScratchDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("penumbra-test-" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// Brute force at `light_samples` per light, one camera ray a pixel, `width` x `height`: a
/// render whose every pixel is the same for the same scene and seed.
inline RenderParams brute_params(int width, int height, int light_samples) {
  RenderParams p;
  p.width = width;
  p.height = height;
  p.pixel_samples = 1;
  p.settings.type = "brute";
  p.settings.set("light_samples", light_samples);
  return p;
}

/// The value a render used for its integrator's parameter `key`, as text ("" when none).
inline std::string used_parameter(const RenderStats& stats, const std::string& key) {
  for (const auto& [k, v] : stats.parameters)
    if (k == key) return parameter_text(v);
  return "";
}

}  // namespace penumbra::test
