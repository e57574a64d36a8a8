// The integrators' building blocks on their own: the sampler's stratification, determinism and
// seeding, the ray batch's routing of results to masks and counters, the sample cache's keys, and
// the block perimeter's table of what it saw.

#include <hwy/targets.h>
#include <catch2/catch.hpp>

#include <algorithm>

#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "integrator/ray_batch.h"
#include "integrator/ring_samples.h"
#include "integrator/sample_cache.h"
#include "integrator/sampler.h"
#include "integrator/shaft.h"
#include "lights/light_model.h"
#include "penumbra/scene_loader.h"
#include "square_scene.h"
#include "test_util.h"

using namespace penumbra;
using namespace penumbra::integrator;

TEST_CASE("scrambled Sobol' points are stratified in every elementary interval", "[sampler]") {
  for (uint64_t seed : {0ull, 1ull, 0x1234567890abcdefull}) {
    // N = 2^m points of the (0,2)-sequence: every box of 2^a x 2^b cells with a + b = m holds
    // exactly one point, scrambled or not.
    for (int m : {2, 4, 6, 8}) {
      const uint32_t n = 1u << m;
      for (int a = 0; a <= m; ++a) {
        const int b = m - a;
        std::vector<int> count(n, 0);
        for (uint32_t i = 0; i < n; ++i) {
          const Sample2 p = sobol2(i, seed);
          REQUIRE(p.u >= 0);
          REQUIRE(p.u < 1);
          REQUIRE(p.v >= 0);
          REQUIRE(p.v < 1);
          const uint32_t cx = uint32_t(p.u * float(1u << a)), cy = uint32_t(p.v * float(1u << b));
          ++count[cy * (1u << a) + cx];
        }
        INFO("seed " << seed << ", m " << m << ", a " << a);
        for (int c : count) CHECK(c == 1);
      }
      // The 1-D sequence: each of the n strata holds one point.
      std::vector<int> strata(n, 0);
      for (uint32_t i = 0; i < n; ++i) ++strata[uint32_t(sobol1(i, seed) * float(n))];
      for (int c : strata) CHECK(c == 1);
    }
  }
}

TEST_CASE("samples are a pure function of seed and index; seeds decorrelate", "[sampler]") {
  // Determinism: the same arguments give the same point, in any order.
  std::vector<Sample2> forward, backward(64);
  for (uint32_t i = 0; i < 64; ++i) forward.push_back(sobol2(i, 77));
  for (uint32_t i = 64; i-- > 0;) backward[i] = sobol2(i, 77);
  for (uint32_t i = 0; i < 64; ++i) {
    CHECK(forward[i].u == backward[i].u);
    CHECK(forward[i].v == backward[i].v);
  }
  // Different seeds scramble differently: the first points differ and stay uniform on average.
  std::set<float> firsts;
  double mean = 0;
  for (uint64_t s = 0; s < 256; ++s) {
    firsts.insert(sobol2(0, mix64(s)).u);
    mean += sobol2(0, mix64(s)).u / 256.0;
  }
  CHECK(firsts.size() > 250);
  CHECK(mean == Approx(0.5).margin(0.06));
  // Pixel seeds differ per pixel and purpose and depend on the render seed.
  std::set<uint64_t> seeds;
  for (uint32_t x = 0; x < 8; ++x)
    for (uint32_t y = 0; y < 8; ++y)
      for (uint32_t purpose = 0; purpose < 4; ++purpose) seeds.insert(pixel_seed(5, x, y, purpose));
  CHECK(seeds.size() == 8 * 8 * 4);
  CHECK(pixel_seed(5, 1, 2, 3) == pixel_seed(5, 1, 2, 3));
  CHECK(pixel_seed(5, 1, 2, 3) != pixel_seed(6, 1, 2, 3));
  // Unit floats stay below 1 for every input.
  CHECK(to_unit_float(0xffffffffu) < 1.0f);
  CHECK(to_unit_float(0) == 0.0f);
}

TEST_CASE("the ray batch writes each ray's result to its mask bit and counts it", "[raybatch]") {
  const Scene scene = test::square_scene();
  const backend::RayQueries rays(scene);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> U(-1, 2);
  // Batches of every size the batch treats differently: one ray, narrow packets, a full 16,
  // and more than 16 (flushed on its own when full).
  for (int n : {1, 3, 4, 7, 8, 13, 16, 21, 40}) {
    backend::QueryCounters counters;
    RayBatch batch(rays, counters);
    std::vector<LaneMask> masks((n + 15) / 16, 0);
    std::vector<uint32_t> tests(n, 0);
    std::vector<bool> expect_visible(n);
    for (int i = 0; i < n; ++i) {
      const Vec3 origin{U(rng), 0, U(rng)}, target{U(rng), 2, U(rng)};
      // Where the segment crosses y = 1: blocked when that point is on the square.
      const Vec3 mid = origin + (target - origin) * 0.5f;
      expect_visible[i] = !(mid.x > 0 && mid.x < 1 && mid.z > 0 && mid.z < 1);
      batch.add(origin, target, &masks[i / 16], LaneMask(1u << (i % 16)), &tests[i]);
    }
    batch.flush();
    batch.flush();  // a second flush traces nothing
    INFO(n << " rays");
    for (int i = 0; i < n; ++i) {
      CHECK(tests[i] == 1);
      CHECK(bool(masks[i / 16] & (1u << (i % 16))) == expect_visible[i]);
    }
    CHECK(counters.visibility_tests == uint64_t(n));
  }
  // A ray of zero length is visible without a query.
  backend::QueryCounters counters;
  RayBatch batch(rays, counters);
  LaneMask mask = 0;
  uint32_t tests = 0;
  batch.add({0.5f, 0, 0.5f}, {0.5f, 0, 0.5f}, &mask, 4, &tests);
  batch.flush();
  CHECK(mask == 4);
  CHECK(tests == 0);
  CHECK(counters.visibility_tests == 0);
}

TEST_CASE("the sample cache finds a position by its exact key", "[samplecache]") {
  SampleCache cache;
  for (int round = 0; round < 2; ++round) {  // the second round reuses the grown table
    cache.clear();
    std::vector<uint32_t> index;
    // Enough keys to grow the table several times.
    for (int i = 0; i < 500; ++i) {
      auto [k, is_new] = cache.find_or_add(i / 37.0, (i % 37) / 37.0);
      CHECK(is_new);
      index.push_back(k);
    }
    for (int i = 0; i < 500; ++i) {
      auto [k, is_new] = cache.find_or_add(i / 37.0, (i % 37) / 37.0);
      CHECK_FALSE(is_new);
      CHECK(k == index[size_t(i)]);
      CHECK(cache[k].s == i / 37.0);
    }
    // A key one ulp away is another sample: no merging of near keys.
    auto [near, near_new] = cache.find_or_add(std::nextafter(1 / 37.0, 1.0), 1 / 37.0);
    CHECK(near_new);
    // Unshared samples never match a key.
    const uint32_t lone = cache.add(0, 0);
    auto [zero, zero_new] = cache.find_or_add(0, 0);
    CHECK_FALSE(zero_new);
    CHECK(zero != lone);
    CHECK(near != lone);
    // Masks stay where they are while samples are added (queued rays point at them).
    LaneMask* first = &cache[index[0]].visible;
    for (int i = 0; i < 300; ++i) cache.find_or_add(10 + i, 0);
    CHECK(first == &cache[index[0]].visible);
  }
}

TEST_CASE("a block's ring speaks for a position only where every perimeter point saw it alike",
          "[samplecache]") {
  RingSamples ring;
  for (int round = 0; round < 2; ++round) {  // the second round reuses the grown table
    ring.clear();
    // Three perimeter points; two share a packet's 200 positions, the third has most of them.
    for (int point = 0; point < 3; ++point) {
      ring.count_point(false);
      for (int i = 0; i < 200; ++i) {
        if (point == 2 && i % 10 == 0) continue;  // positions its packet never split to
        const bool lit = i % 3 != 0 || (i % 3 == 0 && point == 1 && i % 2 == 0);
        ring.add(i / 23.0, (i % 23) / 23.0, 1, lit);
      }
    }
    CHECK(ring.counted() == 3);
    CHECK(ring.agreed(1 / 23.0, 1 / 23.0) == 1);     // i = 1: lit for all three
    CHECK(ring.agreed(3 / 23.0, 3 / 23.0) == 0);     // i = 3: dark for all three
    CHECK(ring.agreed(6 / 23.0, 6 / 23.0) == -1);    // i = 6: lit for the second point only
    CHECK(ring.agreed(10 / 23.0, 10 / 23.0) == -1);  // i = 10: the third never saw it
    CHECK(ring.agreed(0.5, 0.25) == -1);             // nobody did
    CHECK(ring.agreed(std::nextafter(1 / 23.0, 1.0), 1 / 23.0) == -1);  // exact keys only
    // A proven point is lit everywhere: it keeps "lit", never "dark".
    ring.count_point(true);
    CHECK(ring.agreed(1 / 23.0, 1 / 23.0) == 1);
    CHECK(ring.agreed(3 / 23.0, 3 / 23.0) == -1);
    // A point the ring cannot speak for silences it.
    ring.spoil();
    CHECK(ring.agreed(1 / 23.0, 1 / 23.0) == -1);
  }
  ring.clear();
  CHECK(ring.agreed(0, 0) == -1);  // no perimeter point: nothing to say
}

namespace {

ShadingPoint receiver(Vec3 p, Vec3 g) {
  ShadingPoint s;
  s.valid = true;
  s.position = p;
  s.normal = s.geometric_normal = s.horizon_normal = g;
  s.shadow_origin = s.horizon_point = p + g * 1e-4f;
  return s;
}

Vec3 lerp(Vec3 a, Vec3 b, float t) {
  return a + (b - a) * t;
}

}  // namespace

TEST_CASE("a shaft holds every ray from its receivers to its light, and culls what is outside",
          "[shaft]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1, 1), t01(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    // Receivers scattered in a small box, a quad light somewhere else.
    const Vec3 c{u(rng) * 3, u(rng) * 3, u(rng) * 3};
    std::vector<ShadingPoint> pts;
    for (int i = 0; i < 6; ++i)
      pts.push_back(
          receiver(c + Vec3{u(rng), u(rng), u(rng)} * 0.3f, normalize(Vec3{u(rng), 1, u(rng)})));
    std::vector<const ShadingPoint*> refs;
    for (const ShadingPoint& p : pts) refs.push_back(&p);
    const Vec3 corner{u(rng) * 4, 4 + u(rng), u(rng) * 4};
    const Vec3 eu{1 + t01(rng), u(rng) * 0.2f, 0}, ev{0, u(rng) * 0.2f, 1 + t01(rng)};
    const std::vector<Vec3> hull = {corner, corner + eu, corner + eu + ev, corner + ev};
    const Shaft shaft(refs, hull);
    INFO("trial " << trial);
    // Monte Carlo: points on segments from a shadow origin to a point of the light are inside.
    for (int k = 0; k < 200; ++k) {
      const ShadingPoint& p = pts[size_t(rng() % pts.size())];
      const Vec3 l = corner + eu * t01(rng) + ev * t01(rng);
      const Vec3 x = lerp(p.shadow_origin, l, t01(rng));
      Bounds3 b;
      b.extend(x);
      REQUIRE(shaft.may_overlap(b));
      // A tiny triangle around the point may block.
      REQUIRE(shaft.may_block(x, x + Vec3{1e-4f, 0, 0}, x + Vec3{0, 0, 1e-4f}));
    }
    // Far away from both: culled.
    Bounds3 far;
    far.extend(Vec3{50, 50, 50}), far.extend(Vec3{51, 51, 51});
    CHECK_FALSE(shaft.may_overlap(far));
  }
}

TEST_CASE("the shaft's planes cut what its box alone would keep", "[shaft]") {
  // Receivers near the origin, a light high up and to the side: the box corner opposite the
  // diagonal between them is outside the shaft.
  std::vector<ShadingPoint> pts = {receiver({0, 0, 0}, {0, 1, 0}),
                                   receiver({0.1f, 0, 0.1f}, {0, 1, 0})};
  std::vector<const ShadingPoint*> refs = {&pts[0], &pts[1]};
  const std::vector<Vec3> hull = {{5, 5, 0}, {5.1f, 5, 0}, {5.1f, 5, 0.1f}, {5, 5, 0.1f}};
  const Shaft shaft(refs, hull);
  CHECK(shaft.plane_count() > 0);
  Bounds3 corner;  // inside the box around both, far from the diagonal
  corner.extend(Vec3{4.5f, 0.2f, 0}), corner.extend(Vec3{4.9f, 0.5f, 0.05f});
  CHECK_FALSE(shaft.may_overlap(corner));
  // The ground under the receivers is below their tangent plane: receiver culling.
  CHECK(shaft.culls_receivers());
  CHECK_FALSE(shaft.may_block({-1, 0, -1}, {1, 0, -1}, {0, 0, 1}));
  // A blocker on the diagonal is kept.
  CHECK(shaft.may_block({2.4f, 2.5f, 0}, {2.6f, 2.5f, 0}, {2.5f, 2.5f, 0.1f}));
}

TEST_CASE("the occluder tree finds a triangle in a region, and only there", "[shaft]") {
  const Scene scene = test::square_scene();  // the unit square at y = 1
  backend::OccluderTree tree(scene);
  struct BoxQuery final : backend::RegionQuery {
    Bounds3 region;
    bool may_overlap(const Bounds3& b) const override {
      for (int k = 0; k < 3; ++k)
        if (b.hi[k] < region.lo[k] || b.lo[k] > region.hi[k]) return false;
      return true;
    }
    bool may_block(Vec3 a, Vec3 b, Vec3 c) const override {
      Bounds3 t;
      t.extend(a), t.extend(b), t.extend(c);
      return may_overlap(t);
    }
  };
  BoxQuery hit, miss;
  hit.region.extend(Vec3{0.4f, 0.9f, 0.4f}), hit.region.extend(Vec3{0.6f, 1.1f, 0.6f});
  miss.region.extend(Vec3{0.4f, 1.5f, 0.4f}), miss.region.extend(Vec3{0.6f, 2, 0.6f});
  uint64_t visited = 0;
  CHECK(tree.any(hit, &visited));
  CHECK_FALSE(tree.any(miss));
  CHECK(visited > 0);
}

namespace {

bool segment_hits(Vec3 o, Vec3 l, Vec3 a, Vec3 b, Vec3 c) {
  return test::segment_crosses(o, l, a, b, c);
}

}  // namespace

TEST_CASE(
    "one receiver's shaft is the pyramid of its rays: it never drops a triangle a ray "
    "crosses, and drops most of the rest",
    "[shaft]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1, 1), t01(0, 1);
  int culled = 0, outside = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const ShadingPoint p =
        receiver({u(rng), 0, u(rng)}, normalize(Vec3{u(rng) * 0.3f, 1, u(rng) * 0.3f}));
    const std::vector<const ShadingPoint*> refs = {&p};
    const Vec3 corner{u(rng) * 2, 3 + u(rng), u(rng) * 2};
    const Vec3 eu{0.2f + t01(rng), 0, 0}, ev{0, 0, 0.2f + t01(rng)};
    const std::vector<Vec3> hull = {corner, corner + eu, corner + eu + ev, corner + ev};
    const Shaft shaft(refs, hull);
    INFO("trial " << trial);
    for (int k = 0; k < 40; ++k) {
      // A small triangle somewhere between the receiver and the light, often near the rays.
      const Vec3 l = corner + eu * t01(rng) + ev * t01(rng);
      const Vec3 centre = lerp(p.shadow_origin, l, t01(rng)) + Vec3{u(rng), u(rng), u(rng)} * 0.3f;
      const Vec3 a = centre + Vec3{u(rng), u(rng), u(rng)} * 0.1f,
                 b = centre + Vec3{u(rng), u(rng), u(rng)} * 0.1f,
                 c = centre + Vec3{u(rng), u(rng), u(rng)} * 0.1f;
      bool crossed = false;
      for (int r = 0; r < 400 && !crossed; ++r)
        crossed = segment_hits(p.shadow_origin, corner + eu * t01(rng) + ev * t01(rng), a, b, c);
      if (crossed) {
        REQUIRE(shaft.may_block(a, b, c));
      } else {
        ++outside;
        culled += !shaft.may_block(a, b, c);
      }
    }
  }
  // Triangles no sampled ray crossed: most are outside the pyramid, and are culled.
  INFO(culled << " of " << outside);
  CHECK(culled > outside * 3 / 4);
}

// A unit square light 4 above the origin, facing down.
static std::vector<Vec3> square_light_above() {
  return {{-0.5f, 4, -0.5f}, {0.5f, 4, -0.5f}, {0.5f, 4, 0.5f}, {-0.5f, 4, 0.5f}};
}

TEST_CASE("one receiver's shaft drops a triangle beside an edge of its pyramid", "[shaft]") {
  // At height 1 the pyramid's section is the square |x|, |z| <= 0.125. The triangle lies in
  // x + z >= 0.3, outside that square's corner, but each of its corners is inside one of the
  // pyramid's side planes and the shaft straddles its own plane: only the plane through the
  // ray origin and the triangle's edge x + z = 0.3 shows it misses every ray.
  const ShadingPoint p = receiver({0, 0, 0}, {0, 1, 0});
  const Shaft shaft({&p}, square_light_above());
  CHECK_FALSE(shaft.may_block({0.2f, 1, 0.1f}, {0.1f, 1, 0.2f}, {0.3f, 1, 0.3f}));
  // Moved in across the corner (x + z = 0.2), the same triangle crosses rays.
  CHECK(shaft.may_block({0.15f, 1, 0.05f}, {0.05f, 1, 0.15f}, {0.3f, 1, 0.3f}));
  CHECK(segment_hits(p.shadow_origin, {0.45f, 4, 0.45f}, {0.15f, 1, 0.05f}, {0.05f, 1, 0.15f},
                     {0.3f, 1, 0.3f}));
}

TEST_CASE("a receiver's neighbours on its own surface do not count as occluders", "[shaft]") {
  // A point of a gently curved (concave) surface: the triangles around it rise a little above
  // its tangent plane, but every ray to the light leaves above them.
  const ShadingPoint p = receiver({0, 0, 0}, {0, 1, 0});
  const Shaft shaft({&p}, square_light_above());
  for (int i = 0; i < 8; ++i) {
    const float a0 = float(i) * 0.785398f, a1 = a0 + 0.785398f;
    const Vec3 v0{0.01f * std::cos(a0), 2e-4f, 0.01f * std::sin(a0)};
    const Vec3 v1{0.01f * std::cos(a1), 2e-4f, 0.01f * std::sin(a1)};
    CHECK_FALSE(shaft.may_block({0, 0, 0}, v0, v1));
  }
  // A blade standing up beside the point, into the rays' pyramid, does count.
  CHECK(shaft.may_block({0.001f, 0, 0}, {0.001f, 0.05f, 0}, {0.003f, 0.05f, 0.001f}));
}

TEST_CASE("the occluder tree's candidate list is every triangle the query may block", "[shaft]") {
  const Scene scene = load_scene(PENUMBRA_TEST_DATA_DIR "/meshes/bunny.obj");
  backend::OccluderTree tree(scene);
  struct SlabQuery final : backend::RegionQuery {
    float lo, hi;
    bool may_overlap(const Bounds3& b) const override { return b.hi.y >= lo && b.lo.y <= hi; }
    bool may_block(Vec3 a, Vec3 b, Vec3 c) const override {
      return std::max({a.y, b.y, c.y}) >= lo && std::min({a.y, b.y, c.y}) <= hi;
    }
  };
  const TriangleMesh& mesh =
      std::max_element(scene.meshes.begin(), scene.meshes.end(), [](const auto& a, const auto& b) {
        return a.mesh.triangle_count() < b.mesh.triangle_count();
      })->mesh;  // the bunny, not the ground
  float top = -INFINITY, bottom = INFINITY;
  for (Vec3 v : mesh.positions) top = std::max(top, v.y), bottom = std::min(bottom, v.y);
  SlabQuery slab;
  slab.lo = bottom + 0.50f * (top - bottom), slab.hi = bottom + 0.52f * (top - bottom);
  size_t expected = 0;
  for (const auto& t : mesh.triangles)
    expected += slab.may_block(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]);
  REQUIRE(expected > 20);
  backend::TriangleList out;
  uint64_t visited = 0;
  REQUIRE(tree.collect(slab, expected, UINT64_MAX, out, &visited));
  CHECK(out.size() == expected);
  for (size_t i = 0; i < out.size(); ++i) CHECK(slab.may_block(out[i].a, out[i].b, out[i].c));
  // One more than allowed, or too many nodes to visit: incomplete, never a wrong "empty".
  CHECK_FALSE(tree.collect(slab, expected - 1, UINT64_MAX, out));
  CHECK_FALSE(tree.collect(slab, expected, visited / 2, out));
}

TEST_CASE("the shaft tests a run of triangles in SIMD lanes as it tests each alone", "[shaft]") {
  // Receivers on a floor and on a slope (two tangent planes: receiver culling on), one alone
  // (the pyramid), and a line light (the flat shaft): triangles everywhere around, many near
  // the shafts' faces, in runs whose lengths are not whole vectors.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1), t01(0, 1);
  std::vector<ShadingPoint> pts = {receiver({0, 0, 0}, {0, 1, 0}),
                                   receiver({0.3f, 0, 0.2f}, {0, 1, 0}),
                                   receiver({0.1f, 0.05f, -0.2f}, normalize(Vec3{0.2f, 1, 0}))};
  const std::vector<Vec3> rect = {{1, 3, -0.5f}, {2, 3, -0.5f}, {2, 3, 0.5f}, {1, 3, 0.5f}};
  const std::vector<Vec3> line = {{-1, 2, 0}, {1, 2.5f, 0.5f}};
  int kept = 0, culled = 0;
  for (int shape = 0; shape < 4; ++shape) {
    std::vector<const ShadingPoint*> refs;
    for (size_t i = 0; i < (shape % 2 ? 1 : pts.size()); ++i) refs.push_back(&pts[i]);
    const Shaft shaft(refs, shape < 2 ? rect : line);
    for (size_t n : {1, 7, 16, 33, 200}) {
      backend::TriangleList list;
      for (size_t i = 0; i < n; ++i) {
        // Half of them around the rays, half anywhere.
        const std::vector<Vec3>& light = shape < 2 ? rect : line;
        const Vec3 on_ray = lerp(pts[0].position, light[rng() % light.size()], t01(rng));
        const Vec3 centre = i % 2 ? on_ray + Vec3{u(rng), u(rng), u(rng)} * 0.3f
                                  : Vec3{u(rng) * 2, t01(rng) * 3, u(rng) * 2};
        const float size = t01(rng) < 0.5f ? 0.02f : 0.5f;
        list.push_back({centre + Vec3{u(rng), u(rng), u(rng)} * size,
                        centre + Vec3{u(rng), u(rng), u(rng)} * size,
                        centre + Vec3{u(rng), u(rng), u(rng)} * size});
      }
      // Every instruction set the kernel was compiled for that this machine runs (SSE2 to
      // AVX-512), not only the one the dispatch would choose.
      for (int64_t target : hwy::SupportedAndGeneratedTargets()) {
        hwy::SetSupportedTargetsForTest(target);
        std::vector<uint8_t> may(n, 2);
        shaft.which_may_block(list.span(), may.data());
        for (size_t i = 0; i < n; ++i) {
          INFO(hwy::TargetName(target)
               << ", shape " << shape << ", run of " << n << ", triangle " << i);
          REQUIRE(bool(may[i]) == shaft.may_block(list[i].a, list[i].b, list[i].c));
          (may[i] ? kept : culled) += 1;
        }
      }
      hwy::SetSupportedTargetsForTest(0);  // the machine's own again
    }
  }
  // Both answers occur: the comparison says something.
  INFO(kept << " kept, " << culled << " culled");
  CHECK(kept > 100);
  CHECK(culled > 100);
}

TEST_CASE("a light's parameter domain: the square for areas, the segment for lines", "[sampler]") {
  const lights::ParamDomain square =
      lights::make_light_model(RectLight{{0, 1, 0}, {1, 0, 0}, {0, 0, 1}, {1, 1, 1}})->domain();
  const lights::ParamDomain triangle =
      lights::make_light_model(PolygonLight{{{0, 1, 0}, {1, 1, 0}, {0, 1, 1}}, {1, 1, 1}})
          ->domain();
  const lights::ParamDomain segment =
      lights::make_light_model(LinearLight{{0, 1, 0}, {1, 1, 0}, {1, 1, 1}})->domain();
  CHECK(square.axes == 2);
  CHECK(triangle.axes == 2);
  CHECK(segment.axes == 1);
  CHECK(square.has_axis(1));
  CHECK_FALSE(segment.has_axis(1));
  CHECK(segment.has_axis(0));
  // A patch's lattice of 3 points a side: 3 x 3 on the square, 3 on the segment.
  CHECK(square.samples(3) == 9);
  CHECK(segment.samples(3) == 3);
  CHECK(segment.rows(3) == 1);
  CHECK(segment.t(0.7) == 0.0);
  CHECK(square.t(0.7) == 0.7);
  const lights::ParamRect upper{0, 1, 0.5, 1};
  CHECK(square.covers_t(upper, 0.75));
  CHECK_FALSE(square.covers_t(upper, 0.25));
  CHECK(segment.covers_t(upper, 0.25));
  CHECK(square.pair_share() == 0.5f);
  CHECK(segment.pair_share() == 1.0f);
}
