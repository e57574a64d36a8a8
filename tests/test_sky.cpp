// The sky light: its closed form over an open plane, the exact open share under a half-plane,
// the adaptive estimate's advantage over cosine-weighted Monte Carlo at equal error, and how
// scene files and the bare-mesh rig give it.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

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

// ---- Sky maps --------------------------------------------------------------------------------

#include "lights/environment.h"
#include "penumbra/color/image_io.h"

namespace {

// A latitude-longitude map of `width` x `width / 2` whose texel at direction d is f(d).
template <class F>
Image latlong(int width, F f) {
  Image map(width, width / 2);
  auto &R = map.add_channel("R").values, &G = map.add_channel("G").values,
       &B = map.add_channel("B").values;
  for (int j = 0; j < map.height; ++j)
    for (int i = 0; i < map.width; ++i) {
      const double theta = kPi * (j + 0.5) / map.height,
                   phi = 2 * kPi * ((i + 0.5) / map.width - 0.5);
      const Vec3 d{float(std::sin(theta) * std::sin(phi)), float(std::cos(theta)),
                   float(-std::sin(theta) * std::cos(phi))};
      const Vec3 c = f(d);
      const size_t k = size_t(j) * size_t(map.width) + size_t(i);
      R[k] = c.x, G[k] = c.y, B[k] = c.z;
    }
  return map;
}

// The irradiance a map gives normal n, by summing its texels (the quadrature the harmonics
// approximate).
Vec3 summed_irradiance(const Image& map, Vec3 n) {
  Vec3 sum;
  for (int j = 0; j < map.height; ++j) {
    const double theta = kPi * (j + 0.5) / map.height;
    const double solid_angle = (2 * kPi / map.width) * (kPi / map.height) * std::sin(theta);
    for (int i = 0; i < map.width; ++i) {
      const double phi = 2 * kPi * ((i + 0.5) / map.width - 0.5);
      const Vec3 d{float(std::sin(theta) * std::sin(phi)), float(std::cos(theta)),
                   float(-std::sin(theta) * std::cos(phi))};
      const size_t k = size_t(j) * size_t(map.width) + size_t(i);
      const float c = std::max(0.0f, dot(d, n));
      sum += Vec3{map.at("R").values[k], map.at("G").values[k], map.at("B").values[k]} *
             float(c * solid_angle);
    }
  }
  return sum;
}

// Bright above a soft horizon, a warm glow towards +x, dark below.
Vec3 gradient_sky(Vec3 d) {
  const float up = std::max(0.0f, d.y);
  return Vec3{0.2f, 0.4f, 1.0f} * (0.2f + up) + Vec3{2, 1, 0.2f} * std::pow(std::max(0.0f, d.x), 8);
}

}  // namespace

TEST_CASE("a sky map: its directions, averages and irradiance", "[sky][map]") {
  // Directions: the centre column looks along -z, the top row up, +x to the right of centre.
  const Image marks = latlong(64, [](Vec3 d) {
    return Vec3{float(d.x > 0.9f), float(d.y > 0.9f), float(d.z < -0.9f)};
  });
  const lights::Environment env(Vec3{1, 1, 1}, marks);
  CHECK(env.radiance({0, 0, -1}).z == Approx(1));
  CHECK(env.radiance({0, 0, 1}).z == Approx(0));
  CHECK(env.radiance({0, 1, 0}).y == Approx(1));
  CHECK(env.radiance({1, 0, 0}).x == Approx(1));
  CHECK(env.radiance({-1, 0, 0}).x == Approx(0));

  // A constant map is the uniform sky: radiance, averages and irradiance alike.
  const lights::Environment flat(Vec3{2, 2, 2}, latlong(32, [](Vec3) {
                                   return Vec3{0.5f, 1, 1.5f};
                                 }));
  for (Vec3 n : {Vec3{0, 1, 0}, normalize(Vec3{1, -2, 3})}) {
    CHECK(flat.irradiance(n).y == Approx(2 * kPi).epsilon(5e-3));  // the quadrature's
    CHECK(flat.average(n, 0.3f).x == Approx(1).epsilon(1e-4));
  }

  // The harmonics' irradiance against the texels' sum, within 3% of the largest.
  const Image map = latlong(128, gradient_sky);
  const lights::Environment sky(Vec3{1, 1, 1}, map);
  float largest = 0;
  for (Vec3 n : {Vec3{0, 1, 0}, Vec3{1, 0, 0}})
    largest = std::max(largest, summed_irradiance(map, n).x);
  for (Vec3 n : {Vec3{0, 1, 0}, Vec3{1, 0, 0}, Vec3{0, -1, 0}, normalize(Vec3{1, 1, -1}),
                 normalize(Vec3{-2, 1, 0.5f})}) {
    INFO(n.x << " " << n.y << " " << n.z);
    const Vec3 exact = summed_irradiance(map, n), got = sky.irradiance(n);
    CHECK(got.x == Approx(exact.x).margin(0.03 * largest));
    CHECK(got.z == Approx(exact.z).margin(0.03 * largest));
  }
  // Bad maps are errors.
  Image bad = latlong(8, [](Vec3) { return Vec3{1, 1, 1}; });
  bad.at("G");
  bad.find("G")->values[3] = -1;
  CHECK_THROWS_WITH(lights::Environment(Vec3{1, 1, 1}, bad), Catch::Contains("pixel (3, 0)"));
}

TEST_CASE("a sky map lights an open plane by its closed form, by every estimator", "[sky][map]") {
  Scene scene = sky_scene({});
  scene.sky = Vec3{1, 1, 1};
  scene.sky_map = latlong(128, gradient_sky);
  // Open everywhere: the estimators' open share is 1, so the plane shows the closed form (the
  // harmonics'), which is within 3% of the texels' sum.
  const Vec3 closed = lights::Environment(scene.sky, scene.sky_map).irradiance({0, 1, 0});
  const Vec3 summed = summed_irradiance(scene.sky_map, {0, 1, 0});
  CHECK(closed.x == Approx(summed.x).epsilon(0.03));
  for (const auto& [type, samples] : {std::pair{"adaptive", 0}, std::pair{"brute", 64}}) {
    INFO(type);
    const Image img = render(scene, sky_params(type, samples)).image;
    for (float v : img.at("R").values)
      CHECK(v == Approx(closed.x * test::kGroundAlbedo / kPi).epsilon(1e-4));
  }
  // A constant map renders as the uniform sky of that radiance, by either of the adaptive
  // integrator's methods.
  for (const char* method : {"patches", "sampled"}) {
    INFO(method);
    RenderParams p = sky_params("adaptive");
    p.settings.set("sky_method", method);
    Scene flat = sky_scene({test::half_plane_occluder()});
    const Image uniform = render(flat, p).image;
    flat.sky = Vec3{1, 1, 1};
    flat.sky_map = latlong(64, [](Vec3) { return kSky; });
    const Image mapped = render(flat, p).image;
    CHECK(compare_images(mapped, uniform).max_error < 2e-3);
  }
}

TEST_CASE("scene files read sky maps through the registered image readers", "[sky][map][scene]") {
  color::register_image_readers();
  test::ScratchDir dir;
  color::write_exr(dir.file("sky.exr"), latlong(32, gradient_sky));
  const std::string text = R"({
  "camera": {"position": [0, 2, 6], "look_at": [0, 0, 0]},
  "meshes": [{"quad": {"corner": [-5, 0, -5], "edge_u": [0, 0, 10], "edge_v": [10, 0, 0]}}],
  "sky": {"map": "MAP", "radiance": [2, 2, 2]}})";
  auto with = [&](const std::string& map) {
    std::string t = text;
    return t.replace(t.find("MAP"), 3, map);
  };
  const Scene s = parse_json_scene(with("sky.exr"), "scene.json", dir.path().string());
  CHECK(s.sky_map.width == 32);
  CHECK(s.sky.x == 2.0f);
  CHECK(s.background_is_sky);
  CHECK(std::count(s.files.begin(), s.files.end(), dir.file("sky.exr")) == 1);
  CHECK_THROWS_WITH(parse_json_scene(with("none.exr"), "scene.json", dir.path().string()),
                    Catch::Contains("scene.json: /sky/map:") && Catch::Contains("none.exr"));
  CHECK_THROWS_WITH(parse_json_scene(with("sky.hdr"), "scene.json", dir.path().string()),
                    Catch::Contains("unknown image format '.hdr'"));
  // Rays that leave the scene see the map.
  RenderParams p;
  p.width = 16;
  p.pixel_samples = 1;
  const Image img = render(s, p).image;
  CHECK(*std::max_element(img.at("A").values.begin(), img.at("A").values.end()) == 1.0f);
  float sky_pixels = 0;
  for (size_t i = 0; i < img.pixel_count(); ++i)
    if (img.at("A").values[i] == 0) sky_pixels += img.at("B").values[i] > 0;
  CHECK(sky_pixels > 0);
}

TEST_CASE("sky maps as shipped: lossy codecs' small negative texels are clamped and said",
          "[sky][map][scene]") {
  color::register_image_readers();
  test::ScratchDir dir;
  Image map = latlong(32, gradient_sky);
  map.find("G")->values[5] = -3e-6f;  // what DWA compression leaves beside dark texels
  map.find("B")->values[40] = -1.5e-3f;
  color::write_exr(dir.file("lossy.exr"), map);
  const std::string text = R"({
  "camera": {"position": [0, 2, 6], "look_at": [0, 0, 0]},
  "meshes": [{"quad": {"corner": [-5, 0, -5], "edge_u": [0, 0, 10], "edge_v": [10, 0, 0]}}],
  "sky": {"map": "MAP"}})";
  auto with = [&](const std::string& file) {
    std::string t = text;
    return t.replace(t.find("MAP"), 3, file);
  };
  const Scene s = parse_json_scene(with("lossy.exr"), "scene.json", dir.path().string());
  REQUIRE(s.warnings.size() == 1);
  CHECK_THAT(s.warnings[0], Catch::Contains("lossy.exr") &&
                                Catch::Contains("2 negative values clamped to 0") &&
                                Catch::Contains("-0.0015"));
  CHECK(s.sky_map.at("G").values[5] == 0.0f);
  CHECK(s.sky_map.at("B").values[40] == 0.0f);
  // NaN and infinity are no codec's ringing: still refused.
  map.find("R")->values[7] = std::numeric_limits<float>::quiet_NaN();
  color::write_exr(dir.file("nan.exr"), map);
  CHECK_THROWS_WITH(parse_json_scene(with("nan.exr"), "scene.json", dir.path().string()),
                    Catch::Contains("nan.exr") && Catch::Contains("not finite"));
}

TEST_CASE("the adaptive integrator samples a sky map and splits a uniform sky", "[sky][map]") {
  // Measured on Blender's studio lights (docs/BENCHMARKS_HISTORY.md, "Sky maps as shipped"): on a
  // map, cosine-weighted samples beat the patches by FLIP at equal time; a uniform sky keeps them.
  auto settings = [](const char* method) {
    RenderParams p = sky_params("adaptive");
    if (method) p.settings.set("sky_method", method);
    return p;
  };
  Scene mapped = sky_scene({test::half_plane_occluder()});
  mapped.sky = Vec3{1, 1, 1};
  mapped.sky_map = latlong(64, gradient_sky);
  const RenderResult automatic = render(mapped, settings(nullptr));
  const RenderResult sampled = render(mapped, settings("sampled"));
  const RenderResult patches = render(mapped, settings("patches"));
  CHECK(automatic.image.at("R").values == sampled.image.at("R").values);
  CHECK(automatic.image.at("R").values != patches.image.at("R").values);
  // Both estimate the same sky: within a few percent of each other over the row.
  CHECK(compare_images(sampled.image, patches.image).relmse < 2e-3);
  const Scene uniform = sky_scene({test::half_plane_occluder()});
  CHECK(render(uniform, settings(nullptr)).image.at("R").values ==
        render(uniform, settings("patches")).image.at("R").values);
}
