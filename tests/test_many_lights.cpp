// Many lights: the light tree's bound is never low and its picks reach every light; the light
// selection's tail is unbiased (the mean of many seeds converges to the reference within its
// noise); one light renders exactly as without the selection; many lights cost fewer tests.

#include <catch2/catch.hpp>

#include <cmath>
#include <optional>
#include <random>
#include <set>

#include "ground_scene.h"
#include "lights/light_tree.h"
#include "penumbra/irradiance.h"
#include "penumbra/metrics.h"
#include "penumbra/render.h"

using namespace penumbra;

namespace {

// Lights of every type scattered over a `spread` x `spread` m area 2.5-3.5 m above the ground,
// facing down.
std::vector<Light> scattered_lights(int count, uint32_t seed, float spread = 4) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-spread / 2, spread / 2), height(2.5f, 3.5f),
      size(0.1f, 0.5f), power(0.5f, 3);
  std::vector<Light> lights;
  for (int i = 0; i < count; ++i) {
    const Vec3 c{pos(rng), height(rng), pos(rng)};
    const float s = size(rng), e = power(rng);
    switch (i % 4) {
      case 0:
        lights.push_back(RectLight{c, {s, 0, 0}, {0, 0, s}, {e, e, e}});
        break;
      case 1:
        lights.push_back(LinearLight{c, c + Vec3{s, 0, s}, {e, e, e}});
        break;
      case 2:
        lights.push_back(PolygonLight{{c, c + Vec3{s, 0, 0}, c + Vec3{0, 0, s}}, {e, e, e}});
        break;
      default:  // a pentagon, wound to face down
        PolygonLight p;
        for (int k = 0; k < 5; ++k) {
          const float a = -float(2 * kPi) * float(k) / 5;
          p.vertices.push_back(c + Vec3{s * std::cos(a), 0, s * std::sin(a)});
        }
        p.radiance = {e, e, e};
        lights.push_back(p);
    }
  }
  return lights;
}

// The ground seen from 4 m up (8 x 8 m of it), under `lights` lights spread over 16 x 16 m,
// with a field of small square occluders 1 m up.
Scene many_light_scene(int lights, int size) {
  std::vector<TriangleMesh> occluders;
  for (int j = -2; j <= 2; ++j)
    for (int i = -2; i <= 2; ++i)
      occluders.push_back(
          make_quad_mesh({i * 1.6f - 0.3f, 1, j * 1.6f - 0.3f}, {0, 0, 0.6f}, {0.6f, 0, 0}));
  Scene s = test::ground_scene(scattered_lights(1, 1)[0], std::move(occluders), 90, size, size);
  s.camera.position = {0, 4, 0};
  s.lights = scattered_lights(lights, 7, 16);
  return s;
}

// Brute force with every light, `samples` per light, one camera sample per pixel.
Image brute_reference(const Scene& scene, int samples, std::optional<uint64_t> seed = {}) {
  RenderParams ref;
  ref.settings.type = "brute";
  ref.settings.set("light_samples", samples);
  ref.settings.seed = seed;
  ref.pixel_samples = 1;
  return render(scene, ref).image;
}

double image_sum(const Image& image) {
  double sum = 0;
  for (const char* c : {"R", "G", "B"})
    for (float v : image.at(c).values) sum += v;
  return sum;
}

}  // namespace

TEST_CASE("the light tree's bound is never below what its lights give", "[many-lights]") {
  const std::vector<Light> lights = scattered_lights(37, 3);
  std::vector<std::unique_ptr<lights::LightModel>> models;
  for (const Light& l : lights) models.push_back(lights::make_light_model(l));
  const lights::LightTree tree(models);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-3, 3), h(0, 2), n(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    Bounds3 box;
    const Vec3 c{u(rng), h(rng), u(rng)};
    box.extend(c);
    box.extend(c + Vec3{0.3f, 0.2f, 0.3f});
    // The cut covers every light once, as a light or inside a cluster.
    std::vector<uint32_t> one_by_one;
    std::vector<int> clusters;
    tree.cut(box, 0.05, one_by_one, clusters);
    uint32_t covered = uint32_t(one_by_one.size());
    for (int k : clusters) covered += tree.light_count(k);
    CHECK(covered == lights.size());
    // A cluster's bound holds at random points and normals of the box.
    for (int k : clusters) {
      const double bound = tree.bound(k, box);
      for (int s = 0; s < 8; ++s) {
        const Vec3 x = box.lo + Vec3{(box.hi.x - box.lo.x) * (n(rng) + 1) / 2,
                                     (box.hi.y - box.lo.y) * (n(rng) + 1) / 2,
                                     (box.hi.z - box.lo.z) * (n(rng) + 1) / 2};
        const Vec3 normal = normalize(Vec3{n(rng), n(rng) + 1.5f, n(rng)});
        // Sum the cluster's lights by picking every light: sum of pick chance is 1, so the
        // chance-weighted sum of what each gives over many picks is the cluster's total. Here
        // exactly: descend with evenly spaced numbers and sum each distinct light once.
        std::set<uint32_t> seen;
        double total = 0, least_chance = 1;
        for (int q = 0; q < 4096; ++q) {
          double chance = 0;
          const uint32_t l = tree.pick(k, x, normal, (float(q) + 0.5f) / 4096, chance);
          least_chance = std::min(least_chance, chance);
          if (seen.insert(l).second)
            total += luminance(unoccluded_irradiance(lights[l], x, normal));
        }
        CHECK(least_chance > 0);
        // Every light of the cluster that lights x can be picked.
        std::vector<uint32_t> below;
        tree.lights_below(k, below);
        CHECK(below.size() == tree.light_count(k));
        for (uint32_t l : below)
          if (luminance(unoccluded_irradiance(lights[l], x, normal)) > 0) CHECK(seen.count(l));
        CHECK(total <= bound * (1 + 1e-5));
        CHECK(total <= tree.bound_at(k, x, normal) * (1 + 1e-5));
      }
    }
  }
}

TEST_CASE("the light selection's tail is unbiased: the mean of many seeds converges",
          "[many-lights]") {
  // Brute force with the selection against brute force without it: both unbiased, so what
  // differs is the tail's noise only. A large tail and clusters, so that most light goes through
  // the tail's picks; every light type is in the tree.
  const Scene scene = many_light_scene(24, 12);
  const Image reference = brute_reference(scene, 1024);
  const double ref_noise =
      compare_images(brute_reference(scene, 1024, 5), reference).rmse / std::sqrt(2.0);

  RenderParams p;
  p.settings.type = "brute";
  p.settings.set("light_samples", 16);
  p.settings.set("light_selection", true);
  p.settings.set("tail_share", 0.6);
  p.settings.set("minor_lights", "stochastic");
  p.settings.set("clusters", "stochastic");
  p.settings.set("tail_samples", 1);
  p.settings.set("cluster_share", 0.15);
  p.pixel_samples = 1;
  constexpr int kSeeds = 64;
  Image mean;
  std::vector<double> sums;
  double single = 0;
  uint64_t cluster_picks = 0, tail_picks = 0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    p.settings.seed = uint64_t(seed) + 100;
    const RenderResult r = render(scene, p);
    cluster_picks += r.stats.counter("cluster_picks");
    tail_picks += r.stats.counter("tail_picks");
    sums.push_back(image_sum(r.image));
    if (seed == 0) {
      mean = r.image;
      single = compare_images(r.image, reference).rmse;
    } else {
      for (const char* c : {"R", "G", "B"})
        for (size_t i = 0; i < mean.at(c).values.size(); ++i)
          mean.find(c)->values[i] += r.image.at(c).values[i];
    }
  }
  for (const char* c : {"R", "G", "B"})
    for (float& v : mean.find(c)->values) v /= kSeeds;
  CHECK(cluster_picks > 0);
  CHECK(tail_picks > 0);

  // No energy lost or gained: the image's total within 4 standard errors of the reference's.
  double m = 0, var = 0;
  for (double s : sums) m += s / kSeeds;
  for (double s : sums) var += (s - m) * (s - m) / (kSeeds - 1);
  const double expected = image_sum(reference);
  INFO("total " << m << " vs " << expected << ", standard error " << std::sqrt(var / kSeeds));
  CHECK(std::fabs(m - expected) <= 4 * std::sqrt(var / kSeeds) + 4 * ref_noise * 3 * 144);
  CHECK(single > 3 * ref_noise);  // the tail's noise is what is being averaged away
  // Per pixel, the mean's error falls as 1/sqrt(seeds) down to the reference's own noise: a
  // bias would leave a floor.
  const double averaged = compare_images(mean, reference).rmse;
  const double expected_rmse = std::sqrt(single * single / kSeeds + ref_noise * ref_noise);
  INFO("one seed " << single << ", mean of " << kSeeds << " " << averaged << ", expected "
                   << expected_rmse << ", reference noise " << ref_noise);
  CHECK(averaged <= 1.25 * expected_rmse);
}

TEST_CASE("with one light the light selection changes nothing", "[many-lights]") {
  for (const Light& light : {Light(RectLight{{-0.5f, 3, -0.5f}, {1, 0, 0}, {0, 0, 1}, {4, 4, 4}}),
                             Light(LinearLight{{-0.5f, 3, 0}, {0.5f, 3, 0}, {4, 4, 4}})}) {
    const Scene scene = test::ground_scene(light, {test::half_plane_occluder()}, 60, 48, 32);
    for (const char* integrator : {"adaptive", "brute"}) {
      INFO(integrator << " " << light_type_name(light));
      RenderParams p;
      p.settings.type = integrator;
      p.settings.set("light_selection", false);
      const RenderResult off = render(scene, p);
      p.settings.set("light_selection", true);
      const RenderResult on = render(scene, p);
      for (const char* c : {"R", "G", "B", "visibility.tests"})
        CHECK(on.image.at(c).values == off.image.at(c).values);
    }
  }
}

TEST_CASE("with many lights the selection spends fewer tests for the same picture",
          "[many-lights]") {
  const Scene scene = many_light_scene(64, 32);
  const Image reference = brute_reference(scene, 256);
  RenderParams p;
  p.pixel_samples = 1;
  p.settings.set("light_selection", false);
  p.settings.set("exact_first", "off");  // the selection's tests, not the exact solve
  const RenderResult every = render(scene, p);
  p.settings.set("light_selection", true);
  const RenderResult selected = render(scene, p);
  p.tile_size = 8;
  p.threads = 1;
  const RenderResult other_tiles = render(scene, p);
  const double e_every = compare_images(every.image, reference).rmse;
  const double e_selected = compare_images(selected.image, reference).rmse;
  const double mean = image_sum(reference) / (3.0 * 32 * 32);
  INFO("tests " << every.stats.visibility_tests << " -> " << selected.stats.visibility_tests
                << ", rmse " << e_every << " -> " << e_selected << ", image mean " << mean);
  CHECK(selected.stats.visibility_tests * 2 < every.stats.visibility_tests);
  CHECK(e_selected < 0.005 * mean);
  CHECK(selected.stats.counter("major_lights") < selected.stats.counter("lights_evaluated") / 3);
  // Threads and tiles do not change the picks.
  CHECK(other_tiles.image.at("R").values == selected.image.at("R").values);

  // Far lights as clusters, each through its representative: fewer lights looked at, and the
  // error stays within a small share of the light (each cluster holds at most 5% of the cut's
  // bound, and the representative's view stands only for its shadow).
  p.settings.set("cluster_share", 0.05);
  const RenderResult clustered = render(scene, p);
  const double e_clustered = compare_images(clustered.image, reference).rmse;
  auto one_by_one = [](const RenderResult& r) {
    return r.stats.counter("major_lights") + r.stats.counter("minor_lights_coarse");
  };
  INFO("clustered: rmse " << e_clustered << ", lights solved one by one " << one_by_one(clustered)
                          << " vs " << one_by_one(selected) << ", clusters "
                          << clustered.stats.counter("clusters_represented"));
  CHECK(clustered.stats.counter("clusters_represented") > 0);
  CHECK(one_by_one(clustered) * 2 < one_by_one(selected));
  CHECK(e_clustered < 0.02 * mean);
}
