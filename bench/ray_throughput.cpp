// Occlusion-ray throughput of the backend on a benchmark scene, for single rays, 16-wide
// packets of a 4x4 pixel block's points to one light sample, and 16-wide packets of one point to
// 16 light samples, each done through RayQueries and with raw Embree calls on the same rays,
// so the backend's overhead shows as a ratio. Runs on all cores through TBB.
//
//   build/bench/ray_throughput [SCENE.json] [--quick]

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <cstdio>
#include <random>

#include "backend/ray_queries.h"
#include "penumbra/penumbra.h"
#include "penumbra/stopwatch.h"

using namespace penumbra;

namespace {

struct Shadow {
  Vec3 origin, dir;
  float tfar;
};

RTCScene raw_scene(RTCDevice device, const Scene& scene) {
  RTCScene s = rtcNewScene(device);
  for (const SceneMesh& m : scene.meshes) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, m.mesh.positions.size()));
    for (size_t i = 0; i < m.mesh.positions.size(); ++i)
      v[3 * i] = m.mesh.positions[i].x, v[3 * i + 1] = m.mesh.positions[i].y,
            v[3 * i + 2] = m.mesh.positions[i].z;
    auto* ix = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, m.mesh.triangles.size()));
    for (size_t i = 0; i < m.mesh.triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) ix[3 * i + k] = m.mesh.triangles[i][k];
    rtcCommitGeometry(g);
    rtcAttachGeometry(s, g);
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(s);
  return s;
}

// Shadow rays from each pixel's hit to 16 points of the first light, in pixel blocks of 4x4,
// stored [block][sample][lane]: a sample's 16 lanes are the block's 16 points. Blocks with a
// pixel that misses the scene are left out.
std::vector<Shadow> block_shadow_rays(const Scene& scene, const backend::RayQueries& rays,
                                      int res) {
  const auto* rect = std::get_if<RectLight>(&scene.lights[0]);
  const auto* line = std::get_if<LinearLight>(&scene.lights[0]);
  if (!rect && !line) throw InputError("the scene's first light must be a rect or linear light");
  std::vector<Shadow> rays16;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> U(0, 1);
  backend::QueryCounters counters;
  for (int by = 0; by < res; by += 4)
    for (int bx = 0; bx < res; bx += 4) {
      Vec3 targets[16];
      for (Vec3& t : targets)
        t = rect ? rect->corner + rect->edge_u * U(rng) + rect->edge_v * U(rng)
                 : line->a + (line->b - line->a) * U(rng);
      std::vector<Shadow> block;
      bool all_hit = true;
      for (int j = 0; j < 16 && all_hit; ++j) {
        const int x = bx + j % 4, y = by + j / 4;
        auto hit = rays.intersect(
            {scene.camera.position, scene.camera.ray_direction(x + 0.5f, y + 0.5f), 0, INFINITY},
            counters);
        if (!hit) {
          all_hit = false;
          break;
        }
        const Vec3 n = dot(hit->geometric_normal, scene.camera.position - hit->position) > 0
                           ? hit->geometric_normal
                           : -hit->geometric_normal;
        const Vec3 o = hit->position + n * rays.origin_offset(hit->position);
        for (const Vec3& t : targets) {
          const Vec3 d = t - o;
          const float l = length(d);
          block.push_back({o, d / l, l * 0.9999f});
        }
      }
      if (!all_hit) continue;
      for (int s = 0; s < 16; ++s)  // lane-major: for each sample, the 16 points
        for (int j = 0; j < 16; ++j) rays16.push_back(block[size_t(j) * 16 + s]);
    }
  return rays16;
}

// A 16-wide packet of group g: the block's 16 points to one sample, or (point_major) one
// point to its 16 samples.
void fill_packet(backend::ShadowPacket<16>& p, const std::vector<Shadow>& rays16, size_t g,
                 bool point_major) {
  for (int i = 0; i < 16; ++i) {
    const Shadow& r =
        point_major ? rays16[(g / 16) * 256 + size_t(i) * 16 + g % 16] : rays16[g * 16 + size_t(i)];
    p.set(i, r.origin, r.dir, r.tfar);
  }
}

void raw_occluded1(RTCScene raw, const Shadow& s) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r{};
  r.org_x = s.origin.x, r.org_y = s.origin.y, r.org_z = s.origin.z;
  r.dir_x = s.dir.x, r.dir_y = s.dir.y, r.dir_z = s.dir.z;
  r.tnear = 0, r.tfar = s.tfar, r.mask = 0xFFFFFFFFu;
  rtcOccluded1(raw, &ctx, &r);
}

void raw_occluded16(RTCScene raw, const backend::ShadowPacket<16>& p) {
  alignas(64) RTCRay16 r;
  for (int i = 0; i < 16; ++i) {
    r.org_x[i] = p.org_x[i], r.org_y[i] = p.org_y[i], r.org_z[i] = p.org_z[i];
    r.dir_x[i] = p.dir_x[i], r.dir_y[i] = p.dir_y[i], r.dir_z[i] = p.dir_z[i];
    r.tnear[i] = 0, r.tfar[i] = p.tfar[i], r.time[i] = 0, r.mask[i] = 0xFFFFFFFFu, r.id[i] = 0,
    r.flags[i] = 0;
  }
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  int valid[16];
  for (int& v : valid) v = -1;
  rtcOccluded16(valid, raw, &ctx, &r);
}

// Rays per second of `body(first_group, end_group)` over all groups, on all cores.
template <class Body>
double throughput(const char* name, size_t groups, size_t ray_count, Body body) {
  body(0, std::min<size_t>(groups, 64));  // warm up
  const Stopwatch clock;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, groups, 64),
                    [&](const tbb::blocked_range<size_t>& r) { body(r.begin(), r.end()); });
  const double rate = ray_count / clock.seconds();
  std::printf("%-52s %8.2f Mrays/s\n", name, rate / 1e6);
  return rate;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = "data/scenes/bench/dragon-rect.json";
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--quick")
      quick = true;
    else if (a == "--help" || a == "-h") {
      std::printf(
          "usage: ray_throughput [SCENE.json] [--quick]   (run from the repository root)\n");
      return 0;
    } else
      path = a;
  }
  try {
    Scene scene = load_scene(path);
    const int res = quick ? 128 : 512;
    scene.camera.width = scene.camera.height = res;
    backend::RayQueries rays(scene);
    RTCDevice device = rtcNewDevice(nullptr);
    RTCScene raw = raw_scene(device, scene);
    const std::vector<Shadow> rays16 = block_shadow_rays(scene, rays, res);
    const size_t groups = rays16.size() / 16, n = rays16.size();
    std::printf(
        "scene %s, %zu triangles, %zu shadow rays (%d x %d, 16 light samples per pixel), %d "
        "threads\n\n",
        path.c_str(), scene.triangle_count(), n, res, res, tbb::this_task_arena::max_concurrency());

    const double b1 = throughput("backend, single rays", groups, n, [&](size_t g0, size_t g1) {
      backend::QueryCounters c;
      for (size_t i = g0 * 16; i < g1 * 16; ++i)
        rays.occluded({rays16[i].origin, rays16[i].dir, 0, rays16[i].tfar}, c);
    });
    const double r1 = throughput("raw Embree, single rays", groups, n, [&](size_t g0, size_t g1) {
      for (size_t i = g0 * 16; i < g1 * 16; ++i) raw_occluded1(raw, rays16[i]);
    });
    // Packets: 16 points to one sample, then (when every block is whole) one point to 16.
    double packet[2][2] = {};  // [point_major][raw]
    const char* names[2][2] = {
        {"backend, 16-wide packets of 4x4 points", "raw Embree, 16-wide packets of 4x4 points"},
        {"backend, 16-wide packets of 1 point x 16 samples",
         "raw Embree, 16-wide packets of 1 point x 16 samples"}};
    for (int point_major = 0; point_major < 2; ++point_major) {
      if (point_major && groups % 16 != 0) break;
      for (int raw_calls = 0; raw_calls < 2; ++raw_calls)
        packet[point_major][raw_calls] =
            throughput(names[point_major][raw_calls], groups, n, [&](size_t g0, size_t g1) {
              backend::QueryCounters c;
              backend::ShadowPacket<16> p;
              for (size_t g = g0; g < g1; ++g) {
                fill_packet(p, rays16, g, point_major);
                if (raw_calls)
                  raw_occluded16(raw, p);
                else
                  rays.occluded(p, c);
              }
            });
    }
    std::printf(
        "\nbackend / raw Embree: single %.3f, 4x4-point packets %.3f, point x 16 samples %.3f\n",
        b1 / r1, packet[0][0] / packet[0][1], packet[1][1] > 0 ? packet[1][0] / packet[1][1] : 0.0);
    std::printf("packets / single (backend): 4x4 points %.2fx, point x 16 samples %.2fx\n",
                packet[0][0] / b1, packet[1][0] / b1);
    rtcReleaseScene(raw);
    rtcReleaseDevice(device);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ray_throughput: %s\n", e.what());
    return 1;
  }
}
