#include "sky.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "ray_batch.h"
#include "sampler.h"

namespace penumbra::integrator {
namespace {

// An orthonormal frame around n (Duff et al. 2017, "Building an orthonormal basis, revisited").
void frame(Vec3 n, Vec3& t, Vec3& b) {
  const float sign = std::copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  const float c = n.x * n.y * a;
  t = {1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x};
  b = {c, sign + n.y * n.y * a, -n.y};
}

// Adds the sky's light at p to `out`: its unoccluded irradiance (the closed form) times the
// open part's share of it, `open` over `all` (sums over the hemisphere's parts of their share
// of the projected solid angle times their mean radiance, open ones and all). A ratio, as the
// ratio estimator's: an open point gets the closed form exactly, and a map's texels only
// weigh the shadowed part.
void add_sky(const lights::Environment& sky, const ShadingPoint& p, Vec3 open, Vec3 all,
             DirectLight& out) {
  const Vec3 unoccluded = sky.irradiance(p.normal);
  auto ratio = [](float o, float a) { return a > 0 ? std::clamp(o / a, 0.0f, 1.0f) : 0.0f; };
  const Vec3 irradiance =
      unoccluded * Vec3{ratio(open.x, all.x), ratio(open.y, all.y), ratio(open.z, all.z)};
  out.irradiance += irradiance;
  out.unoccluded += luminance(unoccluded);
  out.visible += luminance(irradiance);
}

}  // namespace

Vec3 sky_direction(Vec3 n, double u, double v) {
  Vec3 t, b;
  frame(n, t, b);
  // Just above the horizon at u = 1: a ray along the tangent plane would graze the surface.
  u = std::min(u, 1.0 - 1e-4);
  const double r = std::sqrt(u), phi = 2 * kPi * v;
  return normalize(t * float(r * std::cos(phi)) + b * float(r * std::sin(phi)) +
                   n * float(std::sqrt(1 - u)));
}

void adaptive_sky(const ShadingPoint& p, const lights::Environment& sky, const SkyPatches& patches,
                  uint64_t seed, const backend::RayQueries& rays, backend::QueryCounters& counters,
                  DirectLight& out) {
  const int step0 = 1 << patches.depth;
  const int Nu = patches.rings * step0, Nv = patches.sectors * step0;
  // Corner states on the finest lattice, u in [0, Nu], v in [0, Nv) (v wraps); every u = 0
  // corner is the zenith, kept at (0, 0).
  enum : uint16_t { unknown = 0, queued = 1, open = 2 };  // traced corners: queued, then | open
  thread_local std::vector<uint16_t> state;
  state.assign(size_t(Nu + 1) * size_t(Nv), unknown);
  auto corner = [&](int iu, int iv) -> uint16_t& {
    if (iu == 0) iv = 0;
    return state[size_t(iu) * size_t(Nv) + size_t(iv % Nv)];
  };
  RayBatch batch(rays, counters);
  auto request = [&](int iu, int iv) {
    uint16_t& c = corner(iu, iv);
    if (c != unknown) return;
    c = queued;
    const Vec3 d = sky_direction(p.normal, double(iu) / Nu, double(iv % Nv) / Nv);
    if (dot(d, p.horizon_normal) > 0)  // below the horizon: blocked by the surface itself
      batch.add_direction(p.shadow_origin, d, &c, open, &out.visibility_tests);
  };

  struct Patch {
    int u0, v0, step;
  };
  std::vector<Patch> level, next;
  Vec3 open_part, all_part;
  const bool uniform = sky.uniform();
  // The map's mean over a patch: at its centre, from the pyramid level of its size (one
  // lookup: the level's box is the average), or over its open corners for a mixed one.
  // A patch's angular size: its span in elevation or around, whichever is larger.
  auto angular_radius = [](double u0, double du, double dv) {
    return float(0.5 *
                 std::max(std::asin(std::sqrt(std::min(1.0, u0 + du))) - std::asin(std::sqrt(u0)),
                          2 * kPi * dv * std::sqrt(u0 + du)));
  };
  auto mean = [&](const Patch& q, bool open_corners_only) {
    const double du = double(q.step) / Nu, dv = double(q.step) / Nv;
    const double u0 = double(q.u0) / Nu, v0 = double(q.v0) / Nv;
    const float radius = angular_radius(u0, du, dv);
    if (!open_corners_only)
      return sky.average(sky_direction(p.normal, u0 + 0.5 * du, v0 + 0.5 * dv), radius);
    Vec3 sum;
    int count = 0;
    for (int a : {0, 1})
      for (int b : {0, 1})
        if (corner(q.u0 + a * q.step, q.v0 + b * q.step) & open) {
          sum += sky.average(sky_direction(p.normal, u0 + a * du, v0 + b * dv), radius);
          ++count;
        }
    return count ? sum * (1.0f / float(count)) : Vec3{};
  };
  const double cell = 1.0 / (double(Nu) * double(Nv));  // a lattice cell's share
  // The dithered leaves: a direction each, traced after the last level.
  struct Dither {
    double u, v;   // the direction's parameters
    Vec3 corners;  // the corners' mean of open radiance, less their bilinear value at (u, v)
    double share;  // the patch's share of the projected solid angle
    float radius;  // the patch's angular size, for the map's lookup
    LaneMask seen = 0;
  };
  thread_local std::vector<Dither> dithers;
  dithers.clear();
  auto add_dither = [&](const Patch& q, double share) {
    const uint64_t h = mix64(seed ^ (uint64_t(q.u0) << 32 | uint32_t(q.v0)));
    const double x = to_unit_float(uint32_t(h)), y = to_unit_float(uint32_t(h >> 32));
    const double du = 1.0 / Nu, dv = 1.0 / Nv, u0 = double(q.u0) / Nu, v0 = double(q.v0) / Nv;
    const float radius = angular_radius(u0, du, dv);
    // Open radiance at the corners, (a, b) in {0, 1}^2 along u and v.
    Vec3 c[2][2], mean_open;
    for (int a : {0, 1})
      for (int b : {0, 1}) {
        const bool is_open = corner(q.u0 + a, q.v0 + b) & open;
        c[a][b] = !is_open ? Vec3{}
                  : uniform
                      ? sky.radiance(p.normal)
                      : sky.average(sky_direction(p.normal, u0 + a * du, v0 + b * dv), radius);
        mean_open += c[a][b] * 0.25f;
      }
    const Vec3 bilinear = (c[0][0] * float(1 - y) + c[0][1] * float(y)) * float(1 - x) +
                          (c[1][0] * float(1 - y) + c[1][1] * float(y)) * float(x);
    dithers.push_back({u0 + x * du, v0 + y * dv, mean_open - bilinear, share, radius});
  };
  for (int i = 0; i < patches.rings; ++i)
    for (int j = 0; j < patches.sectors; ++j) level.push_back({i * step0, j * step0, step0});
  while (!level.empty()) {
    for (const Patch& q : level)
      for (int du : {0, q.step})
        for (int dv : {0, q.step}) request(q.u0 + du, q.v0 + dv);
    batch.flush();
    next.clear();
    for (const Patch& q : level) {
      int seen = 0;
      for (int du : {0, q.step})
        for (int dv : {0, q.step}) seen += (corner(q.u0 + du, q.v0 + dv) & open) != 0;
      const double share = double(q.step) * double(q.step) * cell;
      if (seen > 0 && seen < 4 && q.step > 1) {
        const int h = q.step / 2;
        for (int du : {0, h})
          for (int dv : {0, h}) next.push_back({q.u0 + du, q.v0 + dv, h});
        continue;
      }
      const Vec3 whole = uniform ? sky.radiance(p.normal) : mean(q, false);
      all_part += whole * float(share);
      if (seen == 4)
        open_part += whole * float(share);
      else if (seen > 0 && patches.dither && q.step == 1)
        add_dither(q, share);
      else if (seen > 0)
        open_part += (uniform ? whole : mean(q, true)) * float(share * seen / 4.0);
    }
    level.swap(next);
  }
  for (Dither& d : dithers) {
    const Vec3 dir = sky_direction(p.normal, d.u, d.v);
    if (dot(dir, p.horizon_normal) > 0)
      batch.add_direction(p.shadow_origin, dir, &d.seen, 1, &out.visibility_tests);
  }
  batch.flush();
  for (const Dither& d : dithers) {
    const Vec3 along = !d.seen   ? Vec3{}
                       : uniform ? sky.radiance(p.normal)
                                 : sky.average(sky_direction(p.normal, d.u, d.v), d.radius);
    // Not clamped per patch: the correction's mean is what makes it unbiased (add_sky clamps
    // the share of the whole).
    open_part += (d.corners + along) * float(d.share);
  }
  add_sky(sky, p, open_part, all_part, out);
}

void sampled_sky(const ShadingPoint& p, const lights::Environment& sky, int samples, uint64_t seed,
                 const backend::RayQueries& rays, backend::QueryCounters& counters,
                 DirectLight& out) {
  thread_local std::vector<LaneMask> seen;
  thread_local std::vector<Vec3> along;
  seen.assign(size_t(samples), 0);
  along.resize(size_t(samples));
  RayBatch batch(rays, counters);
  for (int s = 0; s < samples; ++s) {
    const Sample2 uv = sobol2(uint32_t(s), seed);
    const Vec3 d = along[size_t(s)] = sky_direction(p.normal, uv.u, uv.v);
    if (dot(d, p.horizon_normal) > 0)
      batch.add_direction(p.shadow_origin, d, &seen[size_t(s)], 1, &out.visibility_tests);
  }
  batch.flush();
  Vec3 open, all;
  for (int s = 0; s < samples; ++s) {
    const Vec3 L = sky.radiance(along[size_t(s)]);
    all += L;
    if (seen[size_t(s)]) open += L;
  }
  add_sky(sky, p, open, all, out);
}

}  // namespace penumbra::integrator
