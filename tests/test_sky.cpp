// The sky light: its closed form over an open plane, the exact open share under a half-plane,
// the adaptive estimate's advantage over cosine-weighted Monte Carlo at equal error, and how
// scene files and the bare-mesh rig give it.

#include <catch2/catch.hpp>

#include <cmath>

#include "ground_scene.h"
#include "penumbra/error.h"
#include "penumbra/metrics.h"
#include "penumbra/render.h"
#include "penumbra/scene_loader.h"
#include "test_util.h"

using namespace penumbra;

namespace {

const Vec3 kSky{0.5f, 1.0f, 2.0f};

// The ground scene lit by the sky alone.
Scene sky_scene(std::vector<TriangleMesh> occluders) {
  Scene s = test::ground_scene(RectLight{}, std::move(occluders), 60, 24, 16);
  s.lights.clear();
  s.sky = kSky;
  return s;
}

RenderParams sky_params(const std::string& type, int samples = 0) {
  RenderParams p;
  p.pixel_samples = 1;
  p.settings.type = type;
  if (samples) p.settings.set("sky_samples", samples);
  return p;
}

}  // namespace

TEST_CASE("a uniform sky over an open plane gives albedo times its radiance", "[sky]") {
  const Scene scene = sky_scene({});
  for (const char* type : {"adaptive", "brute", "ratio"}) {
    INFO(type);
    const Image img = render(scene, sky_params(type, 16)).image;
    for (const char* c : {"R", "G", "B"}) {
      const float expected = test::kGroundAlbedo * (c[0] == 'R'   ? kSky.x
                                                    : c[0] == 'G' ? kSky.y
                                                                  : kSky.z);
      for (float v : img.at(c).values) CHECK(v == Approx(expected).epsilon(1e-5));
    }
  }
}

TEST_CASE("under a half-plane the sky's open share is (1 + sin atan(x / h)) / 2", "[sky]") {
  // The half-plane at height 1 over x < 0 hides the directions whose rays cross y = 1 at x < 0:
  // projected onto the unit disk, the part of it beyond an ellipse of semi-axis sin(phi). Its
  // finite extent (10 wide) lets through directions below 5.7 degrees of elevation, at most 1%
  // of the projected solid angle.
  const Scene scene = sky_scene({test::half_plane_occluder()});
  // Per pixel within 5% of the open sky's radiance (the adaptive estimate's worst is where the
  // edge runs through the zenith), and 1.5% in the RMS over the row.
  const double full = test::kGroundAlbedo * kSky.y;
  for (const auto& [type, samples] : {std::pair{"adaptive", 0}, std::pair{"brute", 4096}}) {
    INFO(type);
    const Image img = render(scene, sky_params(type, samples)).image;
    double sum = 0;
    for (int x = 0; x < img.width; ++x) {
      const Vec3 p = test::ground_point(scene.camera, x, 8);
      const double open = (1 + std::sin(std::atan(double(p.x) / 1.0))) / 2;
      const double got = img.at("G").values[size_t(8 * img.width + x)];
      INFO("x = " << p.x);
      CHECK(got == Approx(full * open).margin(0.05 * full));
      sum += (got - full * open) * (got - full * open);
    }
    CHECK(std::sqrt(sum / img.width) <= 0.015 * full);
  }
}

TEST_CASE("the adaptive sky needs 3x fewer tests than cosine sampling at equal error",
          "[sky][slow]") {
  for (const char* input : {"meshes/bunny.obj", "scenes/default.json"}) {
    INFO(input);
    Scene scene = load_scene(test::data_path(input));
    scene.lights.clear();
    scene.sky = scene.background = Vec3{1, 1, 1};
    auto run = [&](const std::string& type, int samples, uint64_t seed = 0) {
      RenderParams p = sky_params(type, samples);
      p.width = 48;
      p.settings.seed = seed;
      return render(scene, p);
    };
    const int reference_samples = 4096;
    const Image ref = run("brute", reference_samples, 4242).image;
    std::vector<std::pair<int, double>> ladder;
    double tests_per_sample = 0;
    for (int n : {16, 64}) {
      const RenderResult b = run("brute", n);
      ladder.emplace_back(n, compare_images(b.image, ref).rmse);
      tests_per_sample += double(b.stats.visibility_tests) / n / 2;
    }
    const MonteCarloFit fit = fit_monte_carlo(ladder, reference_samples);
    const RenderResult adaptive = run("adaptive", 0);
    const double error = fit.without_reference_noise(compare_images(adaptive.image, ref).rmse);
    const double brute_tests = fit.samples_for(error) * tests_per_sample;
    INFO("adaptive error " << error << ", " << adaptive.stats.visibility_tests
                           << " tests; brute force needs " << brute_tests);
    CHECK(brute_tests >= 3 * double(adaptive.stats.visibility_tests));
  }
}

TEST_CASE("scene files and the bare-mesh rig give a sky", "[sky][scene]") {
  const std::string base = R"({
  "camera": {"position": [0, 2, 6], "look_at": [0, 0, 0]},
  "meshes": [{"quad": {"corner": [-5, 0, -5], "edge_u": [0, 0, 10], "edge_v": [10, 0, 0]}}],
  SKY})";
  auto with = [&](const std::string& sky) {
    std::string text = base;
    return text.replace(text.find("SKY"), 3, sky);
  };
  // A sky alone lights a scene; it is the background unless one is given.
  Scene s = parse_json_scene(with(R"("sky": [0.2, 0.3, 0.4])"), "sky.json", ".");
  CHECK(s.lights.empty());
  CHECK(s.sky.y == Approx(0.3f));
  CHECK(s.background.z == Approx(0.4f));
  s = parse_json_scene(with(R"("sky": {"radiance": [1, 1, 1]}, "background": [0, 0, 0])"),
                       "sky.json", ".");
  CHECK(s.sky.x == 1.0f);
  CHECK(s.background.x == 0.0f);
  CHECK_THROWS_WITH(parse_json_scene(with(R"("sky": [-1, 0, 0])"), "sky.json", "."),
                    Catch::Contains("sky.json: /sky"));
  CHECK_THROWS_WITH(parse_json_scene(with(R"("sky": {"colour": [1, 1, 1]})"), "sky.json", "."),
                    Catch::Contains("/sky/colour: unknown key"));
  CHECK_THROWS_WITH(parse_json_scene(with(R"("background": [0, 0, 0])"), "sky.json", "."),
                    Catch::Contains("missing required key 'lights'"));

  // The rig's dim sky, which --sky replaces (0 turns it off).
  const std::string bunny = test::data_path("meshes/bunny.obj");
  CHECK(load_scene(bunny).sky.x == kBareMeshSky);
  SceneLoadOptions off;
  off.sky = Vec3{0, 0, 0};
  const Scene dark = load_scene(bunny, off);
  CHECK_FALSE(dark.has_sky());
  RenderParams p;
  p.width = 32;
  p.pixel_samples = 1;
  const RenderResult lit = render(load_scene(bunny), p), unlit = render(dark, p);
  CHECK(lit.stats.visibility_tests > unlit.stats.visibility_tests);
  // The umbra is no longer black: without the sky a good part of what the camera sees is, with
  // it (almost) nothing.
  size_t black_lit = 0, black_unlit = 0, surface = 0;
  for (size_t i = 0; i < lit.image.pixel_count(); ++i)
    if (lit.image.at("A").values[i] > 0) {
      ++surface;
      black_lit += lit.image.at("G").values[i] < 1e-3f;
      black_unlit += unlit.image.at("G").values[i] < 1e-3f;
    }
  CHECK(black_unlit > surface / 20);
  CHECK(black_lit <= surface / 200);
}
