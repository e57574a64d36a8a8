// The shadow terminator fix (Hanika 2021): a low-poly sphere with smooth normals is lit where a
// finely tessellated one is, without the facets' staircase, and no contact shadow lightens.

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

#include "penumbra/render.h"
#include "penumbra/scene_loader.h"
#include "test_util.h"

using namespace penumbra;

namespace {

// A UV sphere of radius 1 at `centre`, `segments` around and segments/2 from pole to pole, its
// vertex normals the exact sphere's (OBJ `f v//vn`).
std::string sphere_obj(int segments, Vec3 centre) {
  const int rings = segments / 2;
  std::ostringstream o;
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const double th = M_PI * r / rings, ph = 2 * M_PI * s / segments;
      const double x = std::sin(th) * std::cos(ph), y = std::cos(th),
                   z = std::sin(th) * std::sin(ph);
      o << "v " << centre.x + x << " " << centre.y + y << " " << centre.z + z << "\nvn " << x << " "
        << y << " " << z << "\n";
    }
  const auto id = [&](int r, int s) { return std::to_string(r * segments + s % segments + 1); };
  const auto corner = [&](int r, int s) { return " " + id(r, s) + "//" + id(r, s); };
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      if (r > 0) o << "f" << corner(r, s) << corner(r + 1, s + 1) << corner(r, s + 1) << "\n";
      if (r < rings - 1)
        o << "f" << corner(r, s) << corner(r + 1, s) << corner(r + 1, s + 1) << "\n";
    }
  return o.str();
}

// The sphere, resting on a ground square when `ground`, lit from the side and above so that the
// terminator crosses its visible face and its contact shadow lies on the ground.
Image render_sphere(const test::ScratchDir& dir, int segments, bool terminator_offset,
                    bool ground) {
  const std::string mesh = "sphere" + std::to_string(segments) + ".obj";
  std::ofstream(dir.file(mesh)) << sphere_obj(segments, {0, 1, 0});
  const std::string scene = dir.file("sphere.json");
  std::ofstream(scene) << R"({
    "camera": {"position": [0, 1.6, 5], "look_at": [0, 0.8, 0], "fov": 40, "resolution": [96, 96]},
    "materials": {"grey": {"albedo": [0.8, 0.8, 0.8]}},
    "meshes": [{"file": ")"
                       << mesh << R"(", "material": "grey"})"
                       << (ground ? R"(, {"quad": {"corner": [-4, 0, -4], "edge_u": [0, 0, 8],
                                       "edge_v": [8, 0, 0]}, "material": "grey"})"
                                  : "")
                       << R"(],
    "lights": [{"type": "rect", "corner": [3, 2.2, -0.5], "edge_u": [0, 0, 1], "edge_v": [0, 1, 0],
                "radiance": [30, 30, 30]}],
    "integrator": {"type": "brute", "light_samples": 64, "seed": 1}})";
  RenderParams p;
  p.pixel_samples = 1;
  p.terminator_offset = terminator_offset;
  return render(load_scene(scene), p).image;
}

float peak_of(const Image& img) {
  float peak = 0;
  for (float v : img.at("R").values) peak = std::max(peak, v);
  return peak;
}

}  // namespace

TEST_CASE("the terminator fix lights a low-poly sphere as a fine one", "[render][terminator]") {
  test::ScratchDir dir;
  const Image fine = render_sphere(dir, 256, true, false);
  const float peak = peak_of(fine);
  // Pixels both spheres cover that the fine one lights, and of them those left dark.
  const auto falsely_dark = [&](const Image& test, int& lit) {
    const auto &R = fine.at("R").values, &A = fine.at("A").values;
    const auto &T = test.at("R").values, &B = test.at("A").values;
    int dark = 0;
    lit = 0;
    for (size_t i = 0; i < R.size(); ++i)
      if (A[i] == 1 && B[i] == 1 && R[i] > 0.02f * peak) ++lit, dark += T[i] < 0.3f * R[i];
    return dark;
  };
  int lit = 0;
  const int off = falsely_dark(render_sphere(dir, 16, false, false), lit);
  const int on = falsely_dark(render_sphere(dir, 16, true, false), lit);
  INFO(lit << " lit pixels; falsely dark: " << off << " without the fix, " << on << " with it");
  CHECK(lit > 500);
  CHECK(off > 5);  // the facets' own shadows: a staircase along the terminator
  CHECK(on == 0);
  // A fine sphere barely needs it: the fix moves no pixel of it by more than 1%.
  const Image fine_off = render_sphere(dir, 256, false, false);
  const auto &a = fine.at("R").values, &b = fine_off.at("R").values;
  float worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::fabs(a[i] - b[i]));
  INFO("the fine sphere's largest change: " << worst / peak << " of the peak");
  CHECK(worst < 0.01f * peak);
}

TEST_CASE("the terminator fix lightens no contact shadow", "[render][terminator]") {
  // On the ground: the pixels the fix changes must all be ones the fine sphere lights, if only
  // a little (the soft terminator of an area light); none where the fine sphere's image is
  // black (its underside, its contact shadow).
  test::ScratchDir dir;
  const Image fine = render_sphere(dir, 256, true, true);
  const float peak = peak_of(fine);
  const Image off = render_sphere(dir, 16, false, true), on = render_sphere(dir, 16, true, true);
  const auto &F = fine.at("R").values, &X = off.at("R").values, &Y = on.at("R").values;
  int changed = 0, leaks = 0;
  for (size_t i = 0; i < F.size(); ++i) {
    if (!(std::fabs(Y[i] - X[i]) > 0.01f * peak)) continue;
    ++changed;
    leaks += F[i] < 0.001f * peak;
  }
  INFO(changed << " pixels changed, " << leaks << " of them black in the fine sphere's image");
  CHECK(changed > 20);
  CHECK(leaks == 0);
}
