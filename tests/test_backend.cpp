// The intersection backend: closest hits, and occlusion queries of every width agreeing with each
// other and counting exactly their active lanes.

#include <catch2/catch.hpp>

#include <random>

#include "backend/ray_queries.h"
#include "penumbra/mesh_io.h"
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

TEST_CASE("a blend of vertex normals that cannot shade its triangle gives way to the facet's",
          "[backend]") {
  // Normals a file gave per face corner, merged into one per vertex, as a cube's corners each
  // taking one face's normal: on this square, opposite corners' normals cancel in the middle and
  // the others lie in its plane. Normalising such a blend gave pixels a random direction.
  Scene s = test::square_scene();
  TriangleMesh& q = s.meshes[0].mesh;
  q.normals = {normalize(Vec3{0.3f, 1, 0}), {1, 0, 0}, {0, -1, 0}, {0, 0, 1}};
  RayQueries rays(s);
  QueryCounters c;
  auto hit_at = [&](float x, float z) {
    auto hit = rays.intersect(Ray{{x, 0, z}, {0, 1, 0}, 0, INFINITY}, c);
    REQUIRE(hit);
    return *hit;
  };
  // The centre: corners 0 and 2 nearly cancel, the rest lie in the plane.
  const SurfaceHit centre = hit_at(0.5f, 0.5f);
  CHECK(std::fabs(dot(centre.shading_normal, centre.geometric_normal)) == Approx(1));
  // Near corner 0 the blend is mostly its tilted normal: a shading normal, kept.
  const SurfaceHit near0 = hit_at(0.02f, 0.02f);
  CHECK(std::fabs(dot(near0.shading_normal, centre.geometric_normal)) < 0.99f);
  CHECK(near0.shading_normal.x > 0.2f);
  // Smooth normals are kept as they are.
  q.normals = compute_vertex_normals(q);
  q.normals[2] = normalize(Vec3{0.3f, 1, 0});
  RayQueries smooth(s);
  auto tilted = smooth.intersect(Ray{{0.9f, 0, 0.9f}, {0, 1, 0}, 0, INFINITY}, c);
  REQUIRE(tilted);
  CHECK(tilted->shading_normal.x > 0.05f);
}

TEST_CASE("closest hits in packets are the single rays' hits, to the bit", "[backend]") {
  // The bunny, hit, grazed and missed by rays from around it; counts of 1 to 40 rays (packets
  // of 16, a part-filled one, several).
  Scene s;
  s.add_mesh(read_mesh(std::string(PENUMBRA_TEST_DATA_DIR) + "/meshes/bunny.obj"));
  const Bounds3 b = s.bounds();
  const Vec3 c = (b.lo + b.hi) * 0.5f;
  const float r = length(b.hi - b.lo);
  RayQueries rays(s);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> U(-1, 1);
  int hits = 0, misses = 0;
  for (int count : {1, 5, 16, 17, 40}) {
    std::vector<Ray> batch;
    for (int i = 0; i < count; ++i) {
      const Vec3 from = c + normalize(Vec3{U(rng), U(rng), U(rng)}) * r;
      const Vec3 to = c + Vec3{U(rng), U(rng), U(rng)} * (0.15f * r);
      batch.push_back(Ray{from, normalize(to - from), 0, i % 7 == 3 ? 0.5f * r : INFINITY});
    }
    std::vector<std::optional<SurfaceHit>> packed(static_cast<size_t>(count));
    QueryCounters counters;
    rays.intersect(batch.data(), count, packed.data(), counters);
    CHECK(counters.closest_hit_queries == uint64_t(count));
    for (int i = 0; i < count; ++i) {
      QueryCounters single;
      const std::optional<SurfaceHit> one = rays.intersect(batch[size_t(i)], single);
      REQUIRE(bool(one) == bool(packed[size_t(i)]));
      if (!one) {
        ++misses;
        continue;
      }
      ++hits;
      const SurfaceHit& p = *packed[size_t(i)];
      CHECK(p.t == one->t);
      CHECK(p.position == one->position);
      CHECK(p.shading_normal == one->shading_normal);
      CHECK(p.mesh == one->mesh);
    }
  }
  CHECK(hits > 30);
  CHECK(misses > 3);
}
