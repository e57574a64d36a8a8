#pragma once
// Helpers shared by the tests: a scratch directory per test, paths into data/, a render's
// parameter as used.

#include <cmath>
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

/// Whether the segment o -> o + t_end (l - o) crosses triangle (a, b, c), by Moller-Trumbore in
/// double precision: the shadow-ray test of the tests, independent of Embree.
inline bool segment_crosses(Vec3 o, Vec3 l, Vec3 a, Vec3 b, Vec3 c, double t_end = 1) {
  struct D {
    double x, y, z;
  };
  auto d = [](Vec3 v) { return D{v.x, v.y, v.z}; };
  auto sub = [](D p, D q) { return D{p.x - q.x, p.y - q.y, p.z - q.z}; };
  auto cross = [](D p, D q) {
    return D{p.y * q.z - p.z * q.y, p.z * q.x - p.x * q.z, p.x * q.y - p.y * q.x};
  };
  auto dot = [](D p, D q) { return p.x * q.x + p.y * q.y + p.z * q.z; };
  const D dir = sub(d(l), d(o)), e1 = sub(d(b), d(a)), e2 = sub(d(c), d(a)), h = cross(dir, e2);
  const double det = dot(e1, h);
  if (std::fabs(det) < 1e-14) return false;
  const D s = sub(d(o), d(a));
  const double u = dot(s, h) / det;
  if (u < 0 || u > 1) return false;
  const D q = cross(s, e1);
  const double v = dot(dir, q) / det;
  if (v < 0 || u + v > 1) return false;
  const double t = dot(e2, q) / det;
  return t > 0 && t < t_end;
}

/// The value a render used for its integrator's parameter `key`, as text ("" when none).
inline std::string used_parameter(const RenderStats& stats, const std::string& key) {
  for (const auto& [k, v] : stats.parameters)
    if (k == key) return parameter_text(v);
  return "";
}

}  // namespace penumbra::test
