#pragma once
// Helpers shared by the tests: a scratch directory per test and paths into data/.

#include <filesystem>
#include <random>
#include <string>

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

}  // namespace penumbra::test
