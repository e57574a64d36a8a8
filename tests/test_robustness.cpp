// Numerical robustness and limits: scenes at tiny and huge scales, lights that cut through
// surfaces, points in a light's plane, degenerate triangles; no pixel may be NaN or Inf. And
// oversized work is refused with a message before it allocates.

#include <catch2/catch.hpp>

#include <cmath>

#include "penumbra/error.h"
#include "penumbra/render.h"

using namespace penumbra;

namespace {

// Everything awkward at once, at `scale`: a ground, a tetrahedron with a degenerate (zero-area)
// triangle and a sliver, a rect light above, a rect light standing on the ground (half below
// it; ground points on its line lie in its plane), a triangle light facing away, and a linear
// light lying on the ground.
Scene awkward_scene(float scale) {
  Scene s;
  const Vec3 up{0, 1, 0};
  s.meshes.push_back(
      {"ground",
       make_quad_mesh(Vec3{-4, 0, -4} * scale, Vec3{0, 0, 8} * scale, Vec3{8, 0, 0} * scale), 0});
  TriangleMesh tet;
  tet.positions = {Vec3{0, 0, 0} * scale,        Vec3{1, 0, 0} * scale, Vec3{0, 0, -1} * scale,
                   Vec3{0.3f, 1, -0.3f} * scale, Vec3{2, 0, 0} * scale, Vec3{2, 1e-7f, 0} * scale};
  tet.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}, {1, 1, 3},  // repeated vertex
                   {1, 4, 5}};                                             // a sliver
  tet.normals = compute_vertex_normals(tet);
  s.meshes.push_back({"tet", tet, 0});
  s.lights.push_back(RectLight{
      Vec3{-0.5f, 3, -0.5f} * scale, Vec3{1, 0, 0} * scale, Vec3{0, 0, 1} * scale, {5, 5, 5}});
  s.lights.push_back(RectLight{
      Vec3{1.5f, -0.5f, -1} * scale, Vec3{0, 0, 2} * scale, Vec3{0, 1, 0} * scale, {2, 2, 2}});
  s.lights.push_back(PolygonLight{{Vec3{-1, 2, -1} * scale, Vec3{-1, 2, 1} * scale,
                                   Vec3{1, 2, 0} * scale},  // faces up: away from everything
                                  {3, 3, 3}});
  // Intensity is per unit length: scaled so that its irradiance does not depend on the scale.
  s.lights.push_back(
      LinearLight{Vec3{-3, 0, 1} * scale, Vec3{3, 0, 1} * scale, Vec3{1, 1, 1} * scale});
  s.camera.position = Vec3{2, 3, 5} * scale;
  s.camera.look_at = Vec3{0, 0.3f, 0} * scale;
  s.camera.up = up;
  s.camera.width = 40;
  s.camera.height = 30;
  return s;
}

}  // namespace

TEST_CASE("no pixel is NaN or Inf at any scale, for any integrator", "[robustness]") {
  for (float scale : {1e-3f, 1.0f, 1e4f})
    for (std::string type : {"adaptive", "brute", "ratio"}) {
      INFO("scale " << scale << ", " << type);
      RenderParams p;
      p.settings.type = type;
      if (type != "adaptive") p.settings.set("light_samples", 16);
      const RenderResult r = render(awkward_scene(scale), p);
      size_t bad = 0, lit = 0;
      for (const ImageChannel& c : r.image.channels)
        for (float v : c.values) bad += !std::isfinite(v);
      for (float v : r.image.at("R").values) {
        bad += v < 0;
        lit += v > 0;
      }
      CHECK(bad == 0);
      CHECK(lit > 100);  // and the scene is actually lit
    }
}

TEST_CASE("the same scene at 1e-3 and 1e4 units gives the same image", "[robustness]") {
  // Radiance does not depend on scale (no acne, no leaks, no offsets that stop scaling).
  RenderParams p;
  p.settings.type = "brute";
  p.settings.set("light_samples", 64);
  const RenderResult small = render(awkward_scene(1e-3f), p), big = render(awkward_scene(1e4f), p),
                     unit = render(awkward_scene(1.0f), p);
  double worst_small = 0, worst_big = 0;
  const auto& u = unit.image.at("R").values;
  for (size_t i = 0; i < u.size(); ++i) {
    worst_small = std::max(worst_small, double(std::fabs(small.image.at("R").values[i] - u[i])));
    worst_big = std::max(worst_big, double(std::fabs(big.image.at("R").values[i] - u[i])));
  }
  const float brightest = *std::max_element(u.begin(), u.end());
  // A few pixels on silhouettes may flip; none by much, and the sum hardly moves.
  CHECK(worst_small < 0.5 * brightest);
  CHECK(worst_big < 0.5 * brightest);
  double sum_u = 0, sum_s = 0, sum_b = 0;
  for (size_t i = 0; i < u.size(); ++i)
    sum_u += u[i], sum_s += small.image.at("R").values[i], sum_b += big.image.at("R").values[i];
  CHECK(sum_s == Approx(sum_u).epsilon(0.01));
  CHECK(sum_b == Approx(sum_u).epsilon(0.01));
}

TEST_CASE("work beyond the limits is refused before it allocates", "[robustness][errors]") {
  const Scene scene = awkward_scene(1);
  RenderParams p;
  p.limits.max_triangles = 3;
  CHECK_THROWS_WITH(render(scene, p), Catch::Contains("more than the limit of 3"));
  p = RenderParams{};
  p.limits.max_memory_fraction = 1e-12;  // as if the machine had almost nothing free
  CHECK_THROWS_WITH(render(scene, p), Catch::Contains("this process may use"));
  p = RenderParams{};
  p.limits.max_resolution = 32;
  CHECK_THROWS_WITH(render(scene, p), Catch::Contains("resolution 40x30 out of range (1..32"));
  p = RenderParams{};
  p.settings.type = "brute";
  p.settings.set("light_samples", 1000);
  p.limits.max_samples_per_pixel = 999;
  CHECK_THROWS_WITH(render(scene, p),
                    Catch::Contains("light_samples: value 1000 is above the limit of 999"));
}
