// Embree 3 behind RayQueries. Notes on Debian's Embree 3.13 (docs/DESIGN.md §5): ray masks are
// compiled in, so every ray sets mask = 0xFFFFFFFF or it may miss; occluded rays come back with
// tfar = -inf; packets need alignment and an int valid mask; the device reports errors only
// through its callback, which is turned into exceptions here.

#include "ray_queries.h"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <x86intrin.h>
#include <xmmintrin.h>
#include <cmath>

#include <string>
#include <vector>

#include "penumbra/error.h"

namespace penumbra::backend {
namespace {

// The callback runs inside Embree's C API, which must not be unwound by a C++ exception: it
// records the message, and check_device() throws it once control is back in our code.
void record_device_error(void* user, RTCError code, const char* message) {
  auto* last = static_cast<std::string*>(user);
  if (last->empty())
    *last = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}

template <int N, typename RTCRayN>
void fill_packet(const ShadowPacket<N>& p, RTCRayN& r) {
  for (int i = 0; i < N; ++i) {
    r.org_x[i] = p.org_x[i];
    r.org_y[i] = p.org_y[i];
    r.org_z[i] = p.org_z[i];
    r.dir_x[i] = p.dir_x[i];
    r.dir_y[i] = p.dir_y[i];
    r.dir_z[i] = p.dir_z[i];
    r.tnear[i] = p.tnear[i];
    r.tfar[i] = p.tfar[i];
    r.time[i] = 0;
    r.mask[i] = 0xFFFFFFFFu;
    r.id[i] = unsigned(i);
    r.flags[i] = 0;
  }
}

template <int N, typename RTCRayN>
void read_packet(ShadowPacket<N>& p, const RTCRayN& r, QueryCounters& counters) {
  uint64_t active = 0;
  for (int i = 0; i < N; ++i) {
    active += p.valid[i] != 0;
    p.occluded[i] = p.valid[i] != 0 && r.tfar[i] == -INFINITY;
  }
  counters.visibility_tests += active;
  constexpr int w = QueryCounters::width_index(N);
  counters.queries_by_width[w] += 1;
  counters.active_by_width[w] += active;
}

}  // namespace

struct RayQueries::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  float scene_scale = 1;
  std::string last_error;  // written by record_device_error
  // Per mesh: triangles and vertex normals, for hit records.
  struct MeshData {
    const TriangleMesh* mesh;
    uint32_t material;
  };
  std::vector<MeshData> meshes;

  void check_device(const char* what) {
    RTCError e = rtcGetDeviceError(device);
    if (e != RTC_ERROR_NONE || !last_error.empty())
      throw Error(std::string("during ") + what + ": " +
                  (last_error.empty() ? "Embree error " + std::to_string(int(e)) : last_error));
  }

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

RTCBuildQuality embree_quality(BvhQuality quality) {
  switch (quality) {
    case BvhQuality::low:
      return RTC_BUILD_QUALITY_LOW;
    case BvhQuality::high:
      return RTC_BUILD_QUALITY_HIGH;
    default:
      return RTC_BUILD_QUALITY_MEDIUM;
  }
}

// The mesh's vertices for Embree: shared when the vector has room past its end for the 16-byte
// load Embree does at the last vertex, else copied into a buffer Embree pads.
void set_vertices(RTCGeometry geom, const std::vector<Vec3>& positions) {
  static_assert(sizeof(Vec3) == 3 * sizeof(float));
  if (positions.capacity() > positions.size()) {
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, positions.data(),
                               0, sizeof(Vec3), positions.size());
    return;
  }
  auto* vertices = static_cast<Vec3*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, sizeof(Vec3), positions.size()));
  std::copy(positions.begin(), positions.end(), vertices);
}

}  // namespace

RayQueries::RayQueries(const Scene& scene, BvhQuality quality) : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device)
    throw Error("cannot create Embree device: " + std::to_string(int(rtcGetDeviceError(nullptr))));
  rtcSetDeviceErrorFunction(impl_->device, record_device_error, &impl_->last_error);
  impl_->scene = rtcNewScene(impl_->device);
  // No RTC_SCENE_FLAG_ROBUST: it made shadow rays 14% dearer, and the origin offsets and the
  // watertightness tests (tests/test_backend.cpp) hold without it.
  rtcSetSceneBuildQuality(impl_->scene, embree_quality(quality));

  Bounds3 bounds = scene.bounds();
  impl_->scene_scale =
      bounds.empty() ? 1.0f : std::max(max_abs_component(bounds.lo), max_abs_component(bounds.hi));

  for (size_t m = 0; m < scene.meshes.size(); ++m) {
    const TriangleMesh& mesh = scene.meshes[m].mesh;
    RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    set_vertices(geom, mesh.positions);
    // Index buffers need no padding: always shared.
    static_assert(sizeof(mesh.triangles[0]) == 3 * sizeof(uint32_t));
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                               mesh.triangles.data(), 0, 3 * sizeof(uint32_t),
                               mesh.triangles.size());
    rtcSetGeometryBuildQuality(geom, embree_quality(quality));
    rtcCommitGeometry(geom);
    unsigned id = rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
    impl_->check_device("geometry setup");
    if (id != impl_->meshes.size()) throw Error("Embree assigned an unexpected geometry id");
    impl_->meshes.push_back({&mesh, scene.meshes[m].material});
  }
  rtcCommitScene(impl_->scene);
  impl_->check_device("BVH build");
}

RayQueries::~RayQueries() = default;

// The hit's surface from Embree's answer: triangle `prim` of mesh `geom` at barycentrics (u, v).
SurfaceHit RayQueries::surface_hit(uint32_t geom, uint32_t prim, float u, float v, float t) const {
  const Impl::MeshData& md = impl_->meshes[geom];
  const auto& tri = md.mesh->triangles[prim];
  const float w = 1 - u - v;
  const auto& P = md.mesh->positions;
  SurfaceHit hit;
  hit.t = t;
  // The barycentric position lies on the triangle; origin + t*dir can be off it by the
  // ray's rounding, which matters for the shadow rays spawned here.
  hit.position = P[tri[0]] * w + P[tri[1]] * u + P[tri[2]] * v;
  hit.geometric_normal = normalize(cross(P[tri[1]] - P[tri[0]], P[tri[2]] - P[tri[0]]));
  const auto& N = md.mesh->normals;
  hit.shading_normal = hit.geometric_normal;
  if (!N.empty()) {
    // Unit normals that (nearly) cancel, or a blend within 78 degrees of the facet's plane, are
    // no shading normal of this triangle: normals a file gave per face corner that were merged
    // into one per vertex (a cube's corner taking one face's normal) blend through zero, and
    // normalising what is left gives pixels a random direction, black or lit at random.
    const Vec3 n = N[tri[0]] * w + N[tri[1]] * u + N[tri[2]] * v;
    const float len = length(n);
    if (len > 0.25f && is_finite(n) && std::fabs(dot(n, hit.geometric_normal)) > 0.2f * len)
      hit.shading_normal = n / len;
  }
  hit.terminator_position[0] = hit.terminator_position[1] = hit.position;
  if (!N.empty() && !(hit.shading_normal == hit.geometric_normal))
    for (int side = 0; side < 2; ++side) {
      // Each vertex's tangent plane lifts the point where it lies below it (on the convex
      // side); the lifts blend by the barycentric weights. Nothing moves on a flat or concave
      // patch, so contact shadows keep their origins.
      const float s = side ? -1.0f : 1.0f, weight[3] = {w, u, v};
      Vec3 lifted = hit.position;
      for (int k = 0; k < 3; ++k) {
        const Vec3 nk = N[tri[k]] * s;
        const float below = std::min(0.0f, dot(hit.position - P[tri[k]], nk));
        lifted = lifted - nk * (below * weight[k]);
      }
      if (is_finite(lifted)) hit.terminator_position[side] = lifted;
    }
  if (const auto& C = md.mesh->colors; !C.empty())
    hit.color = C[tri[0]] * w + C[tri[1]] * u + C[tri[2]] * v;
  if (const auto& T = md.mesh->texcoords; !T.empty())
    hit.texcoord = {T[tri[0]].u * w + T[tri[1]].u * u + T[tri[2]].u * v,
                    T[tri[0]].v * w + T[tri[1]].v * u + T[tri[2]].v * v};
  hit.mesh = geom;
  hit.material = md.material;
  return hit;
}

std::optional<SurfaceHit> RayQueries::intersect(const Ray& ray, QueryCounters& counters) const {
  ++counters.closest_hit_queries;
  const uint64_t c0 = __rdtsc();
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = ray.origin.x, rh.ray.org_y = ray.origin.y, rh.ray.org_z = ray.origin.z;
  rh.ray.dir_x = ray.direction.x, rh.ray.dir_y = ray.direction.y, rh.ray.dir_z = ray.direction.z;
  rh.ray.tnear = ray.tnear;
  rh.ray.tfar = ray.tfar;
  rh.ray.time = 0;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  counters.intersect_cycles += __rdtsc() - c0;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  return surface_hit(rh.hit.geomID, rh.hit.primID, rh.hit.u, rh.hit.v, rh.ray.tfar);
}

void RayQueries::intersect(const Ray* rays, int count, std::optional<SurfaceHit>* hits,
                           QueryCounters& counters) const {
  for (int start = 0; start < count; start += 16) {
    const int n = std::min(16, count - start);
    counters.closest_hit_queries += uint64_t(n);
    const uint64_t c0 = __rdtsc();
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);  // coherent: a pixel's samples, a row of pixels
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    for (int i = 0; i < 16; ++i) {
      const Ray& ray = rays[start + std::min(i, n - 1)];
      valid[i] = i < n ? -1 : 0;
      rh.ray.org_x[i] = ray.origin.x, rh.ray.org_y[i] = ray.origin.y,
      rh.ray.org_z[i] = ray.origin.z;
      rh.ray.dir_x[i] = ray.direction.x, rh.ray.dir_y[i] = ray.direction.y,
      rh.ray.dir_z[i] = ray.direction.z;
      rh.ray.tnear[i] = ray.tnear;
      rh.ray.tfar[i] = ray.tfar;
      rh.ray.time[i] = 0;
      rh.ray.mask[i] = 0xFFFFFFFFu;
      rh.ray.id[i] = unsigned(i);
      rh.ray.flags[i] = 0;
      rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, impl_->scene, &context, &rh);
    counters.intersect_cycles += __rdtsc() - c0;
    for (int i = 0; i < n; ++i)
      hits[start + i] =
          rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID
              ? std::nullopt
              : std::optional<SurfaceHit>(surface_hit(rh.hit.geomID[i], rh.hit.primID[i],
                                                      rh.hit.u[i], rh.hit.v[i], rh.ray.tfar[i]));
  }
}

bool RayQueries::occluded(const Ray& ray, QueryCounters& counters) const {
  ++counters.visibility_tests;
  const uint64_t c0 = __rdtsc();
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  RTCRay r;
  r.org_x = ray.origin.x, r.org_y = ray.origin.y, r.org_z = ray.origin.z;
  r.dir_x = ray.direction.x, r.dir_y = ray.direction.y, r.dir_z = ray.direction.z;
  r.tnear = ray.tnear;
  r.tfar = ray.tfar;
  r.time = 0;
  r.mask = 0xFFFFFFFFu;
  r.id = 0;
  r.flags = 0;
  rtcOccluded1(impl_->scene, &context, &r);
  counters.occlusion_cycles += __rdtsc() - c0;
  counters.queries_by_width[0] += 1;
  counters.active_by_width[0] += 1;
  return r.tfar == -INFINITY;
}

namespace {
// Shadow packets use the incoherent context: measured faster than the coherent one here
// (docs/DESIGN.md §5), for brute force's packets (one point to 16 light points) and for the
// adaptive integrator's (16 points of a block to one light point) alike: the coherent context
// made them 20-35% dearer (docs/BENCHMARKS_HISTORY.md, "where the time goes").
template <int N, typename RTCRayN, typename OccludedFn>
void occluded_packet(RTCScene scene, ShadowPacket<N>& packet, QueryCounters& counters,
                     OccludedFn occluded_fn) {
  const uint64_t c0 = __rdtsc();
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  alignas(64) RTCRayN rays;
  fill_packet<N>(packet, rays);
  occluded_fn(packet.valid, scene, &context, &rays);
  read_packet<N>(packet, rays, counters);
  counters.occlusion_cycles += __rdtsc() - c0;
}
}  // namespace

void RayQueries::occluded(ShadowPacket<4>& packet, QueryCounters& counters) const {
  occluded_packet<4, RTCRay4>(impl_->scene, packet, counters, rtcOccluded4);
}
void RayQueries::occluded(ShadowPacket<8>& packet, QueryCounters& counters) const {
  occluded_packet<8, RTCRay8>(impl_->scene, packet, counters, rtcOccluded8);
}
void RayQueries::occluded(ShadowPacket<16>& packet, QueryCounters& counters) const {
  occluded_packet<16, RTCRay16>(impl_->scene, packet, counters, rtcOccluded16);
}

float RayQueries::origin_offset(Vec3 p) const {
  // Relative offset: float rounding of a hit grows with |p|; the scene-scale floor covers points
  // near the origin of a scene that is far from it in size.
  return 4e-5f * std::max(max_abs_component(p), 1e-2f * impl_->scene_scale);
}

void enable_fast_float_mode() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

}  // namespace penumbra::backend
