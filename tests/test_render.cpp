// The renderer against exact answers. The test scene: a ground plane, a half-plane occluder at
// height 1 over x < 0, and a light at height 3 over x in [-0.5, 0.5]. From a ground point at x,
// the occluder's edge hides the light's part x_light < -2x, so the umbra is x < -0.25, the lit
// region x > 0.25, and the penumbra between has an exact closed form (the visible sub-light).

#include <catch2/catch.hpp>

#include <algorithm>
#include <fstream>
#include <set>

#include "ground_scene.h"
#include "penumbra/color/output_transform.h"
#include "penumbra/error.h"
#include "penumbra/irradiance.h"
#include "penumbra/mesh_io.h"
#include "penumbra/plugin.h"
#include "penumbra/render.h"
#include "penumbra/render_settings.h"
#include "penumbra/scene_loader.h"
#include "test_util.h"

using namespace penumbra;

namespace {

using test::ground_point;
constexpr float kAlbedo = test::kGroundAlbedo;

TriangleMesh quad(Vec3 corner, Vec3 eu, Vec3 ev) {
  return make_quad_mesh(corner, eu, ev);
}

// Looking straight down from below the occluder; image x is world x.
Scene half_plane_scene(const Light& light) {
  return test::ground_scene(light, {test::half_plane_occluder()}, 30, 64, 16);
}

const RectLight kRect{{-0.5f, 3, -0.5f}, {1, 0, 0}, {0, 0, 1}, {4, 4, 4}};
const LinearLight kLine{{-0.5f, 3, 0}, {0.5f, 3, 0}, {4, 4, 4}};
const PolygonLight kTriangle{{{-0.5f, 3, -0.5f}, {0.5f, 3, 0}, {-0.5f, 3, 0.5f}}, {4, 4, 4}};
PolygonLight hexagon() {
  PolygonLight h{{}, {4, 4, 4}};
  for (int i = 0; i < 6; ++i) {
    const float a = float(i) * float(kPi) / 3;
    h.vertices.push_back({0.5f * std::cos(a), 3, 0.5f * std::sin(a)});
  }
  return h;
}

// The part of a polygon with x >= x_min.
std::vector<Vec3> clip_x(const std::vector<Vec3>& poly, float x_min) {
  std::vector<Vec3> out;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Vec3 a = poly[i], b = poly[(i + 1) % poly.size()];
    if (a.x >= x_min) out.push_back(a);
    if ((a.x >= x_min) != (b.x >= x_min))
      out.push_back(a + (b - a) * ((x_min - a.x) / (b.x - a.x)));
  }
  return out;
}

// Exact radiance at a ground point: the light's part with x_light > -2x is visible.
float exact_radiance(const Light& light, Vec3 p) {
  const double s0 = std::clamp(0.5 - 2.0 * p.x, 0.0, 1.0);  // parameter of x_light = -2x
  const Vec3 up{0, 1, 0};
  double e;
  if (auto* r = std::get_if<RectLight>(&light))
    e = kPi * r->radiance.x * rect_patch_form_factor(*r, p, up, s0, 1, 0, 1);
  else if (auto* poly = std::get_if<PolygonLight>(&light))
    e = kPi * poly->radiance.x * polygon_form_factor(p, up, clip_x(poly->vertices, -2 * p.x));
  else
    e = std::get<LinearLight>(light).intensity.x *
        linear_light_factor(std::get<LinearLight>(light), p, up, s0, 1);
  return float(kAlbedo / kPi * e);
}

float at(const Image& img, const char* channel, int x, int y) {
  return img.at(channel).values[size_t(y) * size_t(img.width) + size_t(x)];
}

}  // namespace

struct IntegratorCase {
  const char* type;
  int spp;
  float tolerance;    // per pixel, of the lit radiance at x = 1
  int max_depth = 0;  // adaptive: 0 keeps the default
  int initial_patches = 0;
};

TEST_CASE("every integrator matches the exact soft shadow of a half-plane", "[render]") {
  const IntegratorCase cases[] = {
      {"brute", 1024, 0.01f},
      // 1024: the radial parameterisation of polygons stratifies a straight edge less well than
      // a rect's grid, so 256 samples leave noise above the tolerance there.
      {"ratio", 1024, 0.01f},
      {"adaptive", 0, 0.06f},          // defaults: tuned for speed
      {"adaptive", 0, 0.04f, 6, 16}};  // finer: tighter
  for (const IntegratorCase& ic : cases)
    for (const Light& light : {Light(kRect), Light(kLine), Light(kTriangle), Light(hexagon())}) {
      INFO(ic.type << " " << light_type_name(light));
      Scene scene = half_plane_scene(light);
      RenderParams params;
      params.pixel_samples = 1;  // one camera ray a pixel: camera_rays counts pixels
      params.settings.type = ic.type;
      if (ic.spp) params.settings.set("light_samples", ic.spp);
      if (ic.max_depth) params.settings.set("max_depth", ic.max_depth);
      if (ic.initial_patches) params.settings.set("initial_patches", ic.initial_patches);
      // The half-plane's two triangles would be solved exactly: the adaptive method is tested.
      if (std::string(ic.type) == "adaptive") params.settings.set("exact_first", "off");
      RenderResult r = render(scene, params);
      const Image& img = r.image;
      const int y = 8;
      float lit = 0, previous = -1;
      int lit_pixels = 0, umbra_pixels = 0, penumbra_pixels = 0;
      for (int x = 0; x < img.width; ++x) {
        Vec3 p = ground_point(scene.camera, x, y);
        float expected = exact_radiance(light, p), got = at(img, "R", x, y);
        INFO("pixel " << x << " at x=" << p.x << ": expected " << expected << ", got " << got);
        CHECK(got == Approx(expected).margin(ic.tolerance * exact_radiance(light, {1, 0, 0})));
        CHECK(at(img, "A", x, y) == 1.0f);
        if (p.x > 0.26f) {
          ++lit_pixels;
          lit = std::max(lit, got);
          CHECK(at(img, "visibility.fraction", x, y) == Approx(1.0f));
        } else if (p.x < -0.26f) {
          ++umbra_pixels;
          CHECK(got == 0.0f);  // every shadow ray blocked: exactly dark
          CHECK(at(img, "visibility.fraction", x, y) == 0.0f);
        } else {
          ++penumbra_pixels;
          float f = at(img, "visibility.fraction", x, y);
          CHECK(f >= 0.0f);
          CHECK(f <= 1.0f);
        }
        // Monotone across the shadow edge (a little slack for Monte Carlo noise); beyond it the
        // ground darkens again with distance from the light.
        if (p.x < 0.25f)
          CHECK(got >= previous - 0.2f * ic.tolerance * exact_radiance(light, {1, 0, 0}));
        previous = std::max(previous, got);
        if (std::string(ic.type) != "adaptive") CHECK(at(img, "visibility.tests", x, y) > 0);
      }
      CHECK(lit_pixels > 5);
      CHECK(umbra_pixels > 5);
      CHECK(penumbra_pixels > 5);
      CHECK(lit > 0);
      CHECK(r.stats.camera_rays == uint64_t(img.width) * uint64_t(img.height));
      CHECK(r.stats.visibility_tests > 0);
    }
}

TEST_CASE("the image does not depend on thread count or tile size", "[render]") {
  for (std::string type : {"brute", "ratio", "adaptive"})
    for (const char* placement : {"corner", "jittered"}) {
      const bool adaptive = type == "adaptive";
      if (!adaptive && std::string(placement) == "jittered") continue;
      INFO(type << " " << placement);
      Scene scene = half_plane_scene(kRect);
      scene.camera.width = 43;
      scene.camera.height = 29;
      RenderParams one;
      one.threads = 1;
      one.settings.type = type;
      if (adaptive)
        one.settings.set("patch_samples", placement);
      else
        one.settings.set("light_samples", 37);
      RenderParams two = one;
      two.threads = 2;
      two.tile_size = 8;
      RenderResult a = render(scene, one), b = render(scene, two);
      REQUIRE(a.image.channels.size() == b.image.channels.size());
      for (size_t c = 0; c < a.image.channels.size(); ++c)
        CHECK(a.image.channels[c].values == b.image.channels[c].values);
      CHECK(a.stats.visibility_tests == b.stats.visibility_tests);
    }

  // A different seed is different noise around the same answer.
  Scene scene = half_plane_scene(kRect);
  RenderParams one;
  one.settings.type = "brute";
  one.settings.set("light_samples", 37);
  RenderParams other = one;
  other.settings.seed = 12345;
  CHECK(render(scene, other).image.at("R").values != render(scene, one).image.at("R").values);
}

TEST_CASE("tiles go in an order whose every stretch is spread over the image", "[render]") {
  for (auto [tx, ty] : {std::pair{64, 64}, std::pair{37, 21}, std::pair{1, 1}, std::pair{5, 1}}) {
    const std::vector<size_t> order = tile_order(tx, ty);
    std::vector<size_t> sorted = order;
    std::sort(sorted.begin(), sorted.end());
    std::vector<size_t> all(size_t(tx) * size_t(ty));
    for (size_t i = 0; i < all.size(); ++i) all[i] = i;
    CHECK(sorted == all);  // every tile once
  }
  // On a 64 x 64 grid: a quarter holds one tile of each 2 x 2 block, a sixteenth one of each
  // 4 x 4, and neither always the same tile of its block.
  const std::vector<size_t> order = tile_order(64, 64);
  for (int side : {2, 4, 8}) {
    const size_t blocks = size_t(64 / side) * size_t(64 / side);
    std::vector<int> seen(blocks, 0);
    std::set<size_t> places;  // the tile's place in its block
    for (size_t i = 0; i < blocks; ++i) {
      const int x = int(order[i] % 64), y = int(order[i] / 64);
      ++seen[size_t(y / side) * size_t(64 / side) + size_t(x / side)];
      places.insert(size_t(y % side) * size_t(side) + size_t(x % side));
    }
    INFO(side << " x " << side << " blocks");
    CHECK(std::count(seen.begin(), seen.end(), 1) == int(blocks));
    CHECK(places.size() > 1);
  }
}

TEST_CASE("every BVH build quality gives the same image, vertices shared or copied", "[render]") {
  // The bunny on its ground plane: real geometry, with grazing shadow rays along its silhouette.
  Scene shared = load_scene(PENUMBRA_TEST_DATA_DIR "/meshes/bunny.obj");
  const Scene copied = shared;  // a copy has no room past its positions: Embree gets copies
  REQUIRE(shared.meshes.back().mesh.positions.capacity() >
          shared.meshes.back().mesh.positions.size());
  RenderParams p;
  p.width = 48, p.height = 36;
  p.bvh_quality = BvhQuality::medium;
  const RenderResult reference = render(shared, p);
  CHECK(reference.stats.bvh_quality == "medium");
  CHECK(render(copied, p).image.at("R").values == reference.image.at("R").values);
  for (BvhQuality q : {BvhQuality::low, BvhQuality::high, BvhQuality::automatic}) {
    p.bvh_quality = q;
    const RenderResult r = render(shared, p);
    INFO(r.stats.bvh_quality);
    // Another tree tests the same triangles; only rays exactly on an edge may go the other way.
    const auto& a = r.image.at("R").values;
    const auto& b = reference.image.at("R").values;
    size_t differ = 0;
    for (size_t i = 0; i < a.size(); ++i) differ += std::abs(a[i] - b[i]) > 1e-4f;
    CHECK(differ <= a.size() / 100);
  }
  // The automatic choice: the cheap build where the build outweighs the rays.
  CHECK(choose_bvh_quality(2'600'000, 384 * 384, 1) == BvhQuality::low);
  CHECK(choose_bvh_quality(70'000, 1024 * 1024, 1) == BvhQuality::medium);
  CHECK(choose_bvh_quality(2'600'000, 1024 * 1024, 8) == BvhQuality::medium);
  CHECK(std::string(bvh_quality_name(BvhQuality::low)) == "low");
}

TEST_CASE("occlusion queries are counted by width with their lane occupancy", "[render]") {
  for (std::string type : {"brute", "adaptive"}) {
    INFO(type);
    Scene scene = half_plane_scene(kRect);
    scene.camera.width = 32, scene.camera.height = 24;
    RenderParams p;
    p.settings.type = type;
    if (type == "adaptive") p.settings.set("exact_first", "off");  // its rays, not the exact solve
    const RenderStats s = render(scene, p).stats;
    REQUIRE_FALSE(s.query_widths.empty());
    uint64_t active = 0;
    bool sixteen = false;
    for (const QueryWidthStats& w : s.query_widths) {
      CHECK(w.queries > 0);
      CHECK(w.occupancy() > 0);
      CHECK(w.occupancy() <= 1);
      CHECK(w.active_lanes <= w.queries * uint64_t(w.width));
      active += w.active_lanes;
      sixteen |= w.width == 16;
    }
    CHECK(active == s.visibility_tests);  // every test is one active lane of some query
    CHECK(sixteen);                       // both integrators trace 16-wide packets
    CHECK(s.ns_per_visibility_test() > 0);
  }
}

TEST_CASE("a mirror floor shows the lit ceiling it reflects, exactly", "[render]") {
  // A black perfect mirror on the ground, a diffuse ceiling at y = 2 facing down, lit by a light
  // at y = 0.2 facing up. The camera (at y = 0.5, looking down) sees the ceiling only through
  // the mirror.
  Scene s;
  s.materials = {Material{"mirror", {0, 0, 0}, {1, 1, 1}, {}},
                 Material{"ceiling", {kAlbedo, kAlbedo, kAlbedo}, {0, 0, 0}, {}}};
  s.meshes.push_back({"ground", quad({-10, 0, -10}, {0, 0, 20}, {20, 0, 0}), 0});
  s.meshes.push_back({"ceiling", quad({-10, 2, -10}, {20, 0, 0}, {0, 0, 20}), 1});
  const RectLight up{{-0.5f, 0.2f, -0.5f}, {0, 0, 1}, {1, 0, 0}, {4, 4, 4}};
  REQUIRE(up.normal().y == Approx(1));
  s.lights.push_back(up);
  s.camera = half_plane_scene(kRect).camera;

  RenderParams params;
  params.pixel_samples = 1;  // one reflection a pixel
  params.settings.type = "brute";
  params.settings.set("light_samples", 256);
  params.settings.reflection_depth = 0;
  RenderResult flat = render(s, params);
  float sum_flat = 0;
  for (float v : flat.image.at("R").values) sum_flat += v;
  CHECK(sum_flat == 0.0f);
  CHECK(flat.stats.reflection_rays == 0);

  params.settings.reflection_depth = 1;
  RenderResult mirrored = render(s, params);
  CHECK(mirrored.stats.reflection_rays == uint64_t(s.camera.width) * uint64_t(s.camera.height));
  for (int x : {3, 20, 32, 50}) {
    Vec3 d = s.camera.ray_direction(x + 0.5f, 8.5f);
    Vec3 g = s.camera.position + d * (-s.camera.position.y / d.y);
    Vec3 r{d.x, -d.y, d.z};
    Vec3 c = g + r * ((2 - g.y) / r.y);  // the ceiling point seen in the mirror
    float expected = float(kAlbedo / kPi) * rect_irradiance(up, c, {0, -1, 0}).x;
    INFO("pixel " << x);
    CHECK(at(mirrored.image, "R", x, 8) == Approx(expected).epsilon(0.03));
  }
}

TEST_CASE("one side of the resolution alone keeps the camera's aspect ratio", "[render]") {
  Scene scene = half_plane_scene(kRect);
  scene.camera.width = 64, scene.camera.height = 48;
  RenderParams p;
  p.width = 32;
  RenderResult r = render(scene, p);
  CHECK(r.image.width == 32);
  CHECK(r.image.height == 24);
  p = {};
  p.height = 12;
  r = render(scene, p);
  CHECK(r.image.width == 16);
  CHECK(r.image.height == 12);
  p.width = 20;  // both given: as given
  r = render(scene, p);
  CHECK(r.image.width == 20);
  CHECK(r.image.height == 12);
}

TEST_CASE("a light that faces away from everything, and a black image, are said", "[render]") {
  // The rect light above the ground with its edges swapped: it shines up, at nothing.
  RectLight away = kRect;
  std::swap(away.edge_u, away.edge_v);
  Scene scene = half_plane_scene(away);
  scene.camera.width = 16, scene.camera.height = 12;
  const RenderStats s = render(scene, RenderParams{}).stats;
  auto said = [&](const char* what) {
    return std::any_of(s.warnings.begin(), s.warnings.end(),
                       [&](const std::string& w) { return w.find(what) != std::string::npos; });
  };
  CHECK(said("rect light 1 faces away from the whole scene"));
  CHECK(said("the image is black"));
  // The right way round: neither.
  const RenderStats good = render(half_plane_scene(kRect), RenderParams{}).stats;
  for (const std::string& w : good.warnings) {
    CHECK(w.find("faces away") == std::string::npos);
    CHECK(w.find("reaches none") == std::string::npos);
    CHECK(w.find("black") == std::string::npos);
  }
  // A second light under the ground, shining up at its unseen side: it faces the scene, but
  // reaches nothing the camera sees.
  Scene two = half_plane_scene(kRect);
  RectLight under = kRect;
  under.corner.y = -1;
  std::swap(under.edge_u, under.edge_v);  // facing up
  two.lights.push_back(under);
  const RenderStats s2 = render(two, RenderParams{}).stats;
  CHECK(std::count_if(s2.warnings.begin(), s2.warnings.end(), [](const std::string& w) {
          return w.find("rect light 2 reaches none of the surfaces the camera sees") !=
                 std::string::npos;
        }) == 1);
  CHECK(std::none_of(s2.warnings.begin(), s2.warnings.end(),
                     [](const std::string& w) { return w.find("light 1") != std::string::npos; }));
}

TEST_CASE("the bare-mesh rig is exposed so that its brightest surfaces do not clip", "[render]") {
  const Scene scene = load_scene(PENUMBRA_TEST_DATA_DIR "/meshes/bunny.obj");
  CHECK(scene.exposure < 0);
  CHECK(scene.exposure >= -2);
  RenderParams p;
  p.width = 96, p.height = 72;
  const Image image = render(scene, p).image;
  auto clipped = [&](double exposure) {
    color::OutputTransformParams params;
    params.exposure = exposure;
    const std::vector<uint8_t> rgba = color::OutputTransform(params).to_8bit(image);
    size_t n = 0;
    for (size_t i = 0; i < rgba.size(); i += 4)
      n += rgba[i] == 255 || rgba[i + 1] == 255 || rgba[i + 2] == 255;
    return double(n) / double(rgba.size() / 4);
  };
  CHECK(clipped(0) > 0.001);                // unexposed, the lit side of the bunny clips
  CHECK(clipped(scene.exposure) <= 0.001);  // exposed, (almost) nothing does
}

TEST_CASE("bad render parameters are errors", "[render][errors]") {
  Scene scene = half_plane_scene(kRect);
  RenderParams p;
  p.width = 0;
  CHECK_THROWS_AS(render(scene, p), InputError);
  p = {};
  p.settings.type = "brute";
  p.settings.set("light_samples", -3);
  CHECK_THROWS_WITH(render(scene, p),
                    Catch::Contains("light_samples: value -3 out of range [1, 1048576]"));
  p = {};
  p.settings.set("max_depth", "deep", "", "--max-depth");
  CHECK_THROWS_WITH(render(scene, p),
                    Catch::Contains("--max-depth: expected an integer, not 'deep'"));
  p = {};
  p.settings.set("blocks", 5);
  CHECK_THROWS_WITH(render(scene, p),
                    Catch::Contains("unknown value '5' (choices: 4, 8, 16, off)"));
  p = {};
  p.settings.set("noise_treshold", 0.5);  // misspelt: no integrator has it
  CHECK_THROWS_WITH(render(scene, p),
                    Catch::Contains("unknown integrator parameter 'noise_treshold'"));
  p = {};
  p.settings.type = "brute";
  p.settings.set("light_samples", 4);
  p.settings.set("max_depth", 6);  // an adaptive parameter: no effect, said so
  const RenderResult warned = render(scene, p);
  REQUIRE(warned.stats.warnings.size() == 1);
  CHECK_THAT(warned.stats.warnings[0],
             Catch::Contains("max_depth has no effect with the brute integrator"));
  p = {};
  p.settings.type = "magic";
  CHECK_THROWS_WITH(
      render(scene, p),
      Catch::Contains("unknown integrator 'magic' (choices: adaptive, brute, ratio, exact)"));
  p = {};
  p.width = RenderLimits::kMaxResolution + 1;
  CHECK_THROWS_WITH(render(scene, p), Catch::Contains("out of range"));
  scene.lights.clear();
  CHECK_THROWS_WITH(render(scene, {}), Catch::Contains("no lights"));
}

TEST_CASE("a render can be cancelled", "[render]") {
  Scene scene = half_plane_scene(kRect);
  std::atomic<bool> cancel{true};
  RenderParams p;
  p.cancel = &cancel;
  CHECK_THROWS_AS(render(scene, p), CancelledError);
}

TEST_CASE("registered mesh formats and plugins render through every entry point",
          "[render][plugin]") {
  penumbra::test::ScratchDir dir;
  // A tetrahedron in the plugin's ".tri" format.
  const std::string tri = dir.file("tet.tri");
  std::ofstream(tri) << "# a tetrahedron\nv 0 0 0\nv 1 0 0\nv 0 0 -1\nv 0.3 1 -0.3\n"
                        "t 0 2 1\nt 0 1 3\nt 1 2 3\nt 2 0 3\n";
  CHECK_THROWS_WITH(read_mesh(tri), Catch::Contains("unknown mesh format '.tri'"));
  CHECK_THROWS_WITH(load_plugin(dir.file("missing.so")), Catch::Contains("plugin not found"));
  load_plugin(PENUMBRA_TEST_PLUGIN);
  load_plugin(PENUMBRA_TEST_PLUGIN);  // twice is harmless

  MeshFileReport report;
  const TriangleMesh mesh = read_mesh(tri, {}, &report);
  CHECK(mesh.triangle_count() == 4);
  CHECK(report.format == "tri");
  const auto exts = readable_mesh_extensions();
  CHECK(std::count(exts.begin(), exts.end(), "tri") == 1);

  Scene scene = load_scene(tri);  // a bare mesh: ground, camera, light
  REQUIRE(scene.meshes.size() == 2);
  CHECK(scene.meshes[1].mesh.triangle_count() == 4);
  RenderParams params;
  params.width = 48;
  params.height = 36;
  const RenderResult r = render(scene, params);
  const auto& R = r.image.at("R").values;
  const auto& fraction = r.image.at("visibility.fraction").values;
  CHECK(*std::max_element(R.begin(), R.end()) > 0.1f);
  CHECK(*std::min_element(fraction.begin(), fraction.end()) < 0.9f);  // it casts a shadow

  // The reader's errors and the checks every reader gets.
  const std::string bad = dir.file("bad.tri");
  std::ofstream(bad) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nt 0 1 7\n";
  CHECK_THROWS_WITH(read_mesh(bad),
                    Catch::Contains("bad.tri: face 1: vertex index 8 out of range"));
  std::ofstream(bad) << "v 0 0 0\nq 1 2 3\n";
  CHECK_THROWS_WITH(read_mesh(bad), Catch::Contains("bad.tri: line 2: unknown record q"));
  CHECK_THROWS_AS(register_mesh_reader("obj", [](const std::string&) { return PolygonMesh{}; }),
                  Error);
}

TEST_CASE("a scene built in code renders", "[render]") {
  Scene scene;
  const uint32_t white = scene.add_material({"white", {0.8f, 0.8f, 0.8f}, {0, 0, 0}, {}});
  const float ground[] = {-5, 0, -5, 5, 0, -5, 5, 0, 5, -5, 0, 5};
  const uint32_t quads[] = {0, 2, 1, 0, 3, 2};
  scene.add_mesh(make_triangle_mesh(ground, 4, quads, 2), white, "ground");
  scene.add_light(LinearLight{{-1, 2, 0}, {1, 2, 0}, {3, 3, 3}});
  scene.camera = Camera::framing(scene.bounds(), 32, 24);
  const RenderResult r = render(scene);
  CHECK(r.image.width == 32);
  const auto& R = r.image.at("R").values;
  CHECK(*std::max_element(R.begin(), R.end()) > 0);
  CHECK(scene.meshes[0].mesh.normals.size() == 4);
  CHECK(scene.meshes[0].mesh.normals[0].y == Approx(1));

  const uint32_t out_of_range[] = {0, 1, 9};
  CHECK_THROWS_WITH(make_triangle_mesh(ground, 4, out_of_range, 1),
                    Catch::Contains("triangle 0 indexes vertex 9 of 4"));
  CHECK_THROWS_WITH(scene.add_light(LinearLight{{0, 2, 0}, {0, 2, 0}, {1, 1, 1}}),
                    Catch::Contains("zero-length"));
  CHECK_THROWS_AS(scene.add_mesh(TriangleMesh{}, 7, "x"), InputError);
  CHECK_THROWS_AS(scene.add_material({"hot", {2, 0, 0}, {0, 0, 0}, {}}), InputError);
}

TEST_CASE("Blender's cube, its per-corner normals merged, renders its faces without speckle",
          "[render]") {
  // Blender's OBJ export gives each face its own normal at every corner; read one per vertex,
  // a corner keeps one face's normal and the blends across a face pass through zero. Normalised,
  // they pointed anywhere: pixels went black or lit at random. A blend that cannot shade its
  // triangle now takes the facet's normal, so a face varies smoothly.
  Scene scene = load_scene(test::data_path("scenes/bench/cube-large-light.json"));
  scene.meshes.erase(scene.meshes.begin());  // the floor: every covered pixel is the cube's
  RenderParams p;
  p.width = 96;
  p.pixel_samples = 1;
  p.settings.type = "brute";
  p.settings.set("light_samples", 64);
  const Image img = render(scene, p).image;
  const auto &G = img.at("G").values, &A = img.at("A").values;
  int covered = 0, speckles = 0;
  for (int y = 1; y + 1 < img.height; ++y)
    for (int x = 1; x + 1 < img.width; ++x) {
      std::vector<float> around;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const size_t j = size_t((y + dy) * img.width + x + dx);
          if (A[j] > 0) around.push_back(G[j]);
        }
      if (around.size() < 9) continue;  // the cube's inside only: no silhouette, no crease
      ++covered;
      std::nth_element(around.begin(), around.begin() + 4, around.end());
      const float median = around[4], v = G[size_t(y * img.width + x)];
      speckles += std::fabs(v - median) > 0.5f * median + 1e-4f;
    }
  INFO(covered << " covered pixels, " << speckles << " speckles");
  REQUIRE(covered > 300);
  CHECK(speckles <= covered / 100);  // a crease between two faces may cross a 3x3 window
}

TEST_CASE("render settings come from one table, each set and checked by its row", "[render]") {
  std::set<std::string> keys;
  for (const ParameterInfo& s : render_settings()) {
    INFO(s.key);
    CHECK(keys.insert(s.key).second);
    CHECK(find_render_setting(s.key) == &s);
    CHECK_FALSE(s.help.empty());
    CHECK_FALSE(s.default_text.empty());
  }
  for (const char* key : {"width", "height", "pixel_samples", "threads", "tile_size",
                          "reflection_depth", "terminator_offset", "bvh_quality"})
    CHECK(keys.count(key));
  RenderParams p;
  set_render_setting(p, "width", int64_t(320), "width=");
  set_render_setting(p, "height", std::string("200"), "--height");
  set_render_setting(p, "pixel_samples", int64_t(4), "pixel_samples=");
  set_render_setting(p, "threads", int64_t(3), "threads=");
  set_render_setting(p, "tile_size", int64_t(32), "tile_size=");
  set_render_setting(p, "reflection_depth", int64_t(2), "reflection_depth=");
  set_render_setting(p, "terminator_offset", std::string("off"), "--terminator-offset");
  set_render_setting(p, "bvh_quality", std::string("high"), "bvh_quality=");
  CHECK(p.width == 320);
  CHECK(p.height == 200);
  CHECK(p.pixel_samples == 4);
  CHECK(p.threads == 3);
  CHECK(p.tile_size == 32);
  CHECK(p.settings.reflection_depth == 2);
  CHECK_FALSE(p.terminator_offset);
  CHECK(p.bvh_quality == BvhQuality::high);
  // Out of range, of another kind, or no such setting: errors naming where the value was given.
  CHECK_THROWS_WITH(set_render_setting(p, "pixel_samples", int64_t(0), "pixel_samples="),
                    Catch::Contains("pixel_samples=") && Catch::Contains("out of range"));
  CHECK_THROWS_WITH(set_render_setting(p, "width", std::string("wide"), "--width"),
                    Catch::Contains("--width") && Catch::Contains("expected an integer"));
  CHECK_THROWS_WITH(set_render_setting(p, "bvh_quality", std::string("best"), "bvh_quality="),
                    Catch::Contains("best"));
  CHECK_THROWS_AS(set_render_setting(p, "widht", int64_t(1), "widht="), InputError);
  CHECK(p.width == 320);  // a refused value changes nothing
}
