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

namespace {

// One point's adaptive sky: the corner states of the finest lattice, u in [0, Nu], v in [0, Nv)
// (v wraps; every u = 0 corner is the zenith, kept at (0, 0)), the patches of each level, and
// the dithered leaves, whose directions are traced after the last level.
class AdaptiveSky {
 public:
  AdaptiveSky(const ShadingPoint& p, const lights::Environment& sky, const SkyPatches& patches,
              uint64_t seed, const backend::RayQueries& rays, backend::QueryCounters& counters,
              DirectLight& out)
      : p_(p),
        sky_(sky),
        patches_(patches),
        seed_(seed),
        out_(out),
        batch_(rays, counters),
        step0_(1 << patches.depth),
        Nu_(patches.rings * step0_),
        Nv_(patches.sectors * step0_),
        cell_(1.0 / (double(Nu_) * double(Nv_))),
        uniform_(sky.uniform()) {
    state_.assign(size_t(Nu_ + 1) * size_t(Nv_), kUnknown);
    dithers_.clear();
  }

  void run() {
    std::vector<Patch> level, next;
    for (int i = 0; i < patches_.rings; ++i)
      for (int j = 0; j < patches_.sectors; ++j) level.push_back({i * step0_, j * step0_, step0_});
    while (!level.empty()) {
      for (const Patch& q : level)
        for (int du : {0, q.step})
          for (int dv : {0, q.step}) request(q.u0 + du, q.v0 + dv);
      batch_.flush();
      next.clear();
      for (const Patch& q : level) classify(q, next);
      level.swap(next);
    }
    trace_dithers();
    add_sky(sky_, p_, open_part_, all_part_, out_);
  }

 private:
  enum : uint16_t { kUnknown = 0, kQueued = 1, kOpen = 2 };  // traced: queued, then | open
  struct Patch {
    int u0, v0, step;
  };
  struct Dither {
    double u, v;   // the direction's parameters
    Vec3 corners;  // the corners' mean of open radiance, less their bilinear value at (u, v)
    double share;  // the patch's share of the projected solid angle
    float radius;  // the patch's angular size, for the map's lookup
    LaneMask seen = 0;
  };

  uint16_t& corner(int iu, int iv) {
    if (iu == 0) iv = 0;
    return state_[size_t(iu) * size_t(Nv_) + size_t(iv % Nv_)];
  }
  Vec3 direction(double u, double v) const { return sky_direction(p_.normal, u, v); }

  void request(int iu, int iv) {
    uint16_t& c = corner(iu, iv);
    if (c != kUnknown) return;
    c = kQueued;
    const Vec3 d = direction(double(iu) / Nu_, double(iv % Nv_) / Nv_);
    if (dot(d, p_.horizon_normal) > 0)  // below the horizon: blocked by the surface itself
      batch_.add_direction(p_.shadow_origin, d, &c, kOpen, &out_.visibility_tests);
  }

  // A patch's angular size: its span in elevation or around, whichever is larger.
  static float angular_radius(double u0, double du, double dv) {
    return float(0.5 *
                 std::max(std::asin(std::sqrt(std::min(1.0, u0 + du))) - std::asin(std::sqrt(u0)),
                          2 * kPi * dv * std::sqrt(u0 + du)));
  }

  // The map's mean over a patch: at its centre, from the pyramid level of its size (one lookup:
  // the level's box is the average), or over its open corners for a mixed one.
  Vec3 mean(const Patch& q, bool open_corners_only) {
    const double du = double(q.step) / Nu_, dv = double(q.step) / Nv_;
    const double u0 = double(q.u0) / Nu_, v0 = double(q.v0) / Nv_;
    const float radius = angular_radius(u0, du, dv);
    if (!open_corners_only) return sky_.average(direction(u0 + 0.5 * du, v0 + 0.5 * dv), radius);
    Vec3 sum;
    int count = 0;
    for (int a : {0, 1})
      for (int b : {0, 1})
        if (corner(q.u0 + a * q.step, q.v0 + b * q.step) & kOpen) {
          sum += sky_.average(direction(u0 + a * du, v0 + b * dv), radius);
          ++count;
        }
    return count ? sum * (1.0f / float(count)) : Vec3{};
  }

  // A patch whose corners are all open or all blocked counts as such; a mixed one splits 2 x 2
  // into `next`, or at the last level takes the share of its open corners, or a dither.
  void classify(const Patch& q, std::vector<Patch>& next) {
    int seen = 0;
    for (int du : {0, q.step})
      for (int dv : {0, q.step}) seen += (corner(q.u0 + du, q.v0 + dv) & kOpen) != 0;
    const double share = double(q.step) * double(q.step) * cell_;
    if (seen > 0 && seen < 4 && q.step > 1) {
      const int h = q.step / 2;
      for (int du : {0, h})
        for (int dv : {0, h}) next.push_back({q.u0 + du, q.v0 + dv, h});
      return;
    }
    const Vec3 whole = uniform_ ? sky_.radiance(p_.normal) : mean(q, false);
    all_part_ += whole * float(share);
    if (seen == 4)
      open_part_ += whole * float(share);
    else if (seen > 0 && patches_.dither && q.step == 1)
      add_dither(q, share);
    else if (seen > 0)
      open_part_ += (uniform_ ? whole : mean(q, true)) * float(share * seen / 4.0);
  }

  void add_dither(const Patch& q, double share) {
    const uint64_t h = mix64(seed_ ^ (uint64_t(q.u0) << 32 | uint32_t(q.v0)));
    const double x = to_unit_float(uint32_t(h)), y = to_unit_float(uint32_t(h >> 32));
    const double du = 1.0 / Nu_, dv = 1.0 / Nv_, u0 = double(q.u0) / Nu_, v0 = double(q.v0) / Nv_;
    const float radius = angular_radius(u0, du, dv);
    // Open radiance at the corners, (a, b) in {0, 1}^2 along u and v.
    Vec3 c[2][2], mean_open;
    for (int a : {0, 1})
      for (int b : {0, 1}) {
        const bool is_open = corner(q.u0 + a, q.v0 + b) & kOpen;
        c[a][b] = !is_open   ? Vec3{}
                  : uniform_ ? sky_.radiance(p_.normal)
                             : sky_.average(direction(u0 + a * du, v0 + b * dv), radius);
        mean_open += c[a][b] * 0.25f;
      }
    const Vec3 bilinear = (c[0][0] * float(1 - y) + c[0][1] * float(y)) * float(1 - x) +
                          (c[1][0] * float(1 - y) + c[1][1] * float(y)) * float(x);
    dithers_.push_back({u0 + x * du, v0 + y * dv, mean_open - bilinear, share, radius});
  }

  void trace_dithers() {
    for (Dither& d : dithers_) {
      const Vec3 dir = direction(d.u, d.v);
      if (dot(dir, p_.horizon_normal) > 0)
        batch_.add_direction(p_.shadow_origin, dir, &d.seen, 1, &out_.visibility_tests);
    }
    batch_.flush();
    for (const Dither& d : dithers_) {
      const Vec3 along = !d.seen    ? Vec3{}
                         : uniform_ ? sky_.radiance(p_.normal)
                                    : sky_.average(direction(d.u, d.v), d.radius);
      // Not clamped per patch: the correction's mean is what makes it unbiased (add_sky clamps
      // the share of the whole).
      open_part_ += (d.corners + along) * float(d.share);
    }
  }

  const ShadingPoint& p_;
  const lights::Environment& sky_;
  const SkyPatches& patches_;
  uint64_t seed_;
  DirectLight& out_;
  RayBatch batch_;
  const int step0_, Nu_, Nv_;
  const double cell_;  // a lattice cell's share
  const bool uniform_;
  Vec3 open_part_, all_part_;
  // Reused on each thread: their capacity stays.
  static thread_local std::vector<uint16_t> state_;
  static thread_local std::vector<Dither> dithers_;
};

thread_local std::vector<uint16_t> AdaptiveSky::state_;
thread_local std::vector<AdaptiveSky::Dither> AdaptiveSky::dithers_;

}  // namespace

void adaptive_sky(const ShadingPoint& p, const lights::Environment& sky, const SkyPatches& patches,
                  uint64_t seed, const backend::RayQueries& rays, backend::QueryCounters& counters,
                  DirectLight& out) {
  AdaptiveSky(p, sky, patches, seed, rays, counters, out).run();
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
