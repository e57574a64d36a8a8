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

/// The value a render used for its integrator's parameter `key`, as text ("" when none).
inline std::string used_parameter(const RenderStats& stats, const std::string& key) {
  for (const auto& [k, v] : stats.parameters)
    if (k == key) return parameter_text(v);
  return "";
}

}  // namespace penumbra::test
