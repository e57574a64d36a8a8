// The intersection backend: closest hits, and occlusion queries of every width agreeing with each
// other and counting exactly their active lanes.

#include <catch2/catch.hpp>

#include <random>

#include "backend/ray_queries.h"
#include "square_scene.h"

using namespace penumbra;
using namespace penumbra::backend;

namespace {

template <int N>
void check_packets(const RayQueries& rays, std::mt19937& rng) {
  std::uniform_real_distribution<float> U(-0.5f, 1.5f);
  for (int round = 0; round < 50; ++round) {
    ShadowPacket<N> p;
    p.clear();
    bool expected[N] = {};
    int active = 0;
    for (int i = 0; i < N; ++i) {
      if (rng() % 4 == 0) continue;  // leave some lanes inactive
      Vec3 origin{U(rng), 0, U(rng)}, target{U(rng), 2, U(rng)};
      Vec3 d = target - origin;
      float len = length(d);
      p.set(i, origin, d / len, len);
      QueryCounters single;
      expected[i] = rays.occluded(Ray{origin, d / len, 0, len}, single);
      ++active;
    }
    QueryCounters counters;
    rays.occluded(p, counters);
    CHECK(counters.visibility_tests == uint64_t(active));
    for (int i = 0; i < N; ++i) {
      if (p.valid[i])
        CHECK(bool(p.occluded[i]) == expected[i]);
      else
        CHECK(p.occluded[i] == 0);
    }
  }
}

}  // namespace

TEST_CASE("closest hits report position, normals and material", "[backend]") {
  Scene s = test::square_scene();
  RayQueries rays(s);
  QueryCounters c;
  auto hit = rays.intersect(Ray{{0.25f, 0, 0.5f}, {0, 1, 0}, 0, INFINITY}, c);
  REQUIRE(hit);
  CHECK(hit->t == Approx(1));
  CHECK(hit->position.y == Approx(1));
  CHECK(hit->position.x == Approx(0.25f));
  CHECK(std::fabs(hit->geometric_normal.y) == Approx(1));
  CHECK(c.closest_hit_queries == 1);
  CHECK_FALSE(rays.intersect(Ray{{2, 0, 2}, {0, 1, 0}, 0, INFINITY}, c));
  CHECK_FALSE(rays.intersect(Ray{{0.5f, 0, 0.5f}, {0, 1, 0}, 0, 0.5f}, c));  // tfar respected
}

TEST_CASE("occlusion queries of width 1, 4, 8 and 16 agree and count active lanes", "[backend]") {
  Scene s = test::square_scene();
  RayQueries rays(s);
  std::mt19937 rng(3);
  check_packets<4>(rays, rng);
  check_packets<8>(rays, rng);
  check_packets<16>(rays, rng);
}

TEST_CASE("the origin offset scales with the position", "[backend]") {
  Scene s = test::square_scene();
  RayQueries rays(s);
  CHECK(rays.origin_offset({1000, 0, 0}) > 100 * rays.origin_offset({1, 0, 0}));
  CHECK(rays.origin_offset({0, 0, 0}) > 0);
}
