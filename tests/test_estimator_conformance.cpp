// The contract every estimator keeps, run against every registered integrator (the built-in
// ones and the framework's test estimator, estimators/plain_ratio.cpp), every light type and
// the sky: where nothing blocks a light the image is its closed form; finer settings converge to
// a brute-force reference, with many lights (the selection on) and a sky; the image does not
// depend on threads or tiles; a cancel ends the render; tests and counters add up.

#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <set>

#include "estimators/plain_ratio.h"
#include "ground_scene.h"
#include "integrator/direct_light_estimator.h"
#include "penumbra/error.h"
#include "penumbra/irradiance.h"
#include "penumbra/render.h"

using namespace penumbra;

namespace {

// Every integrator, with the test estimator registered once.
std::vector<std::string> all_integrators() {
  static const bool registered = [] {
    integrator::register_integrator(test::plain_ratio_integrator());
    return true;
  }();
  (void)registered;
  return integrator_names();
}

const RectLight kRect{{-0.5f, 3, -0.5f}, {1, 0, 0}, {0, 0, 1}, {4, 4, 4}};
const LinearLight kLine{{-0.5f, 2.5f, 0.3f}, {0.5f, 2.5f, -0.2f}, {4, 4, 4}};
const PolygonLight kTriangle{{{-0.5f, 3, -0.5f}, {0.5f, 3, 0}, {-0.5f, 3, 0.5f}}, {4, 4, 4}};
PolygonLight hexagon() {
  PolygonLight h{{}, {4, 4, 4}};
  for (int i = 0; i < 6; ++i) {
    const float a = float(i) * float(kPi) / 3;
    h.vertices.push_back({0.4f + 0.5f * std::cos(a), 2.8f, 0.5f * std::sin(a)});
  }
  return h;
}
std::vector<Light> light_types() {
  return {kRect, kLine, kTriangle, hexagon()};
}

const std::vector<float>& channel(const Image& image, const char* name) {
  return image.at(name).values;
}

RenderParams params_for(const std::string& name) {
  RenderParams p;
  p.pixel_samples = 1;
  p.settings.type = name;
  return p;
}

// The setting of the integrator's quality knob that its own mapping expects to give `error`.
void set_quality(RenderParams& p, const std::string& name, double error) {
  const integrator::QualityKnob& knob = integrator::find_integrator(name)->quality;
  REQUIRE(!knob.parameter.empty());
  const double value = std::clamp(knob.for_error(error), knob.min, knob.max);
  if (knob.integer)
    p.settings.set(knob.parameter, int(std::lround(value)));
  else
    p.settings.set(knob.parameter, value);
}

// A ground plane with a tilted square over it, lit by the three kinds of light at once (so that
// the light selection works) and a sky.
Scene shadowed_scene() {
  Scene s = test::ground_scene(
      kRect, {make_quad_mesh({-0.3f, 0.8f, -0.4f}, {0.5f, 0.2f, 0}, {0, 0.1f, 0.6f})}, 40, 24, 18);
  s.lights.push_back(kLine);
  s.lights.push_back(hexagon());
  s.sky = {0.3f, 0.3f, 0.3f};
  return s;
}

double relative_rmse(const Image& a, const Image& ref) {
  const auto &x = channel(a, "R"), &y = channel(ref, "R");
  double sum = 0, mean = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sum += double(x[i] - y[i]) * double(x[i] - y[i]);
    mean += y[i];
  }
  mean /= double(x.size());
  return std::sqrt(sum / double(x.size())) / mean;
}

}  // namespace

TEST_CASE("every estimator gives the closed form where nothing blocks the light", "[conformance]") {
  for (const std::string& name : all_integrators())
    for (const bool sky : {false, true})
      for (const Light& light : light_types()) {
        INFO(name << ", " << light_type_name(light) << (sky ? ", with a sky" : ""));
        Scene scene = test::ground_scene(light, {}, 30, 12, 12);
        if (sky) scene.sky = {0.5f, 0.5f, 0.5f};
        const RenderResult r = render(scene, params_for(name));
        const bool exact = integrator::find_integrator(name)->unoccluded_exact;
        for (int y = 0; y < 12; ++y)
          for (int x = 0; x < 12; ++x) {
            const Vec3 p = test::ground_point(scene.camera, x, y);
            const double e =
                luminance(unoccluded_irradiance(light, p, {0, 1, 0})) + (sky ? kPi * 0.5 : 0.0);
            const double expected = test::kGroundAlbedo / kPi * e;
            const size_t i = size_t(y) * 12 + size_t(x);
            INFO("pixel " << x << ", " << y);
            // Nothing blocked: every estimator's visible light is all of its unoccluded light.
            CHECK(channel(r.image, "visibility.fraction")[i] == Approx(1.0f).epsilon(1e-6));
            CHECK(channel(r.image, "R")[i] == Approx(expected).epsilon(exact ? 1e-4 : 0.05));
          }
      }
}

TEST_CASE("every estimator converges to brute force, with many lights and a sky", "[conformance]") {
  const Scene scene = shadowed_scene();
  RenderParams reference = params_for("brute");
  reference.settings.set("light_samples", 2048);
  reference.settings.set("sky_samples", 2048);
  const RenderResult ref = render(scene, reference);
  for (const std::string& name : all_integrators()) {
    INFO(name);
    RenderParams coarse = params_for(name), fine = params_for(name);
    set_quality(coarse, name, 0.05);
    set_quality(fine, name, 0.005);
    coarse.settings.set("light_selection", true);  // off by default for the baselines
    fine.settings.set("light_selection", true);
    if (name != "adaptive") fine.settings.set("sky_samples", 512);
    const RenderResult c = render(scene, coarse), f = render(scene, fine);
    const double coarse_error = relative_rmse(c.image, ref.image);
    const double fine_error = relative_rmse(f.image, ref.image);
    INFO("relative RMSE: coarse " << coarse_error << ", fine " << fine_error);
    CHECK(fine_error < 0.02);
    CHECK(fine_error < coarse_error);
    // The selection was at work, from the framework: every point had its major lights.
    CHECK(f.stats.counter("major_lights") > 0);
    CHECK(f.stats.counter("lights_evaluated") >= f.stats.counter("major_lights"));
  }
}

TEST_CASE("every estimator's image does not depend on threads or tiles", "[conformance]") {
  const Scene scene = shadowed_scene();
  for (const std::string& name : all_integrators()) {
    INFO(name);
    RenderParams one = params_for(name), two = params_for(name);
    one.threads = 1;
    one.tile_size = 4;
    two.threads = 2;
    two.tile_size = 64;
    const RenderResult a = render(scene, one), b = render(scene, two);
    for (const char* c : {"R", "G", "B", "visibility.tests", "visibility.fraction"})
      CHECK(channel(a.image, c) == channel(b.image, c));
    CHECK(a.stats.visibility_tests == b.stats.visibility_tests);
    // Counters of time (shaft_nanoseconds) are the only ones that may differ.
    auto counts = [](const RenderStats& s) {
      std::vector<std::pair<std::string, uint64_t>> c;
      for (const auto& kv : s.counters)
        if (kv.first.find("nanoseconds") == std::string::npos) c.push_back(kv);
      return c;
    };
    CHECK(counts(a.stats) == counts(b.stats));
  }
}

TEST_CASE("every estimator stops on a cancel and counts what it traced", "[conformance]") {
  const Scene scene = shadowed_scene();
  for (const std::string& name : all_integrators()) {
    INFO(name);
    // A cancel given before the render, and one given after its first tile.
    std::atomic<bool> cancel{true};
    RenderParams p = params_for(name);
    p.cancel = &cancel;
    CHECK_THROWS_AS(render(scene, p), CancelledError);
    cancel = false;
    p.tile_size = 4;
    p.threads = 1;
    p.progress = [&](size_t done, size_t) {
      if (done >= 1) cancel = true;
    };
    CHECK_THROWS_AS(render(scene, p), CancelledError);

    const RenderResult r = render(scene, params_for(name));
    // Every visibility test belongs to a pixel, and counters have one name each.
    double per_pixel = 0;
    for (float t : channel(r.image, "visibility.tests")) per_pixel += t;
    CHECK(uint64_t(per_pixel) == r.stats.visibility_tests);
    CHECK(r.stats.visibility_tests > 0);
    // ... and none is named as a parameter (--stats puts both under the integrator's name).
    std::set<std::string> names;
    for (const auto& c : r.stats.counters) CHECK(names.insert(c.first).second);
    for (const auto& p : r.stats.parameters) CHECK_FALSE(names.count(p.first));
  }
}
