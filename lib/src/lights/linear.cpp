// The linear light: a segment a->b of isotropic point emitters of intensity I per unit length.
// Everything Penumbra knows of it: checks, closed form, patches, sampling, scene-file spelling.

#include <algorithm>
#include <cmath>

#include "../shading/glossy_lobe.h"
#include "form_factor.h"
#include "light_model.h"
#include "penumbra/irradiance.h"

namespace penumbra {

double linear_light_factor(const LinearLight& light, Vec3 x, Vec3 n, double u0, double u1) {
  using namespace lights;
  D3 a = to_d(light.a), ab = sub(to_d(light.b), a), dn = to_d(n);
  double len = dlen(ab);
  if (len <= 0 || u1 <= u0) return 0;
  D3 T = scale(ab, 1 / len);
  D3 xa = sub(to_d(x), a);
  double t_x = ddot(xa, T);               // x's coordinate along the axis, from a
  D3 foot_to_x = sub(xa, scale(T, t_x));  // x - P0
  double d2 = ddot(foot_to_x, foot_to_x);
  // A point on the line itself sees an infinite irradiance; clamp the distance so it stays
  // finite (such points are inside the emitter and never shaded in practice).
  double d2_min = 1e-12 * len * len;
  if (d2 < d2_min) d2 = d2_min;
  double A = -ddot(dn, foot_to_x);                  // n . (P0 - x)
  double B = ddot(dn, T);                           // n . T
  double lo = u0 * len - t_x, hi = u1 * len - t_x;  // t range relative to P0
  // Horizon: keep the part of the segment where A + B t >= 0.
  if (std::fabs(B) < 1e-300) {
    if (A <= 0) return 0;
  } else {
    double t_star = -A / B;
    if (B > 0)
      lo = std::max(lo, t_star);
    else
      hi = std::min(hi, t_star);
  }
  if (hi <= lo) return 0;
  auto primitive = [&](double t) {
    double r = std::sqrt(d2 + t * t);
    return A * t / (d2 * r) - B / r;
  };
  return std::max(0.0, primitive(hi) - primitive(lo));
}

Vec3 linear_irradiance(const LinearLight& light, Vec3 x, Vec3 n) {
  return light.intensity * float(linear_light_factor(light, x, n));
}

namespace lights {
namespace {

class LinearModel final : public LightModelOf<LinearModel> {
 public:
  using LightModel::sample;
  explicit LinearModel(const LinearLight& light)
      : LightModelOf(light.intensity, light.intensity), light_(light), length_(light.length()) {}

  ParamDomain domain() const override { return {1}; }
  Vec3 point(double s, double) const override {
    return light_.a + (light_.b - light_.a) * float(s);
  }
  std::vector<Vec3> hull() const override { return {light_.a, light_.b}; }
  double factor(Vec3 x, Vec3 n, const ParamRect& p) const override {
    return linear_light_factor(light_, x, n, p.s0, p.s1);
  }
  // The lobe's density over r^2 along the segment, by 8-point Gauss-Legendre on each of four
  // pieces: there is no closed form for a segment of point emitters through an LTC.
  double lobe_share(const shading::GlossyLobe& lobe, Vec3 x, const ParamRect& p) const override {
    static constexpr double kNode[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                        0.9602898564975363};
    static constexpr double kWeight[4] = {0.3626837833783620, 0.3137066458778873,
                                          0.2223810344533745, 0.1012285362903763};
    const D3 a = sub(to_d(light_.a), to_d(x)), ab = sub(to_d(light_.b), to_d(light_.a));
    const double piece = (p.s1 - p.s0) / 4;
    double sum = 0;
    for (int k = 0; k < 4; ++k) {
      const double centre = p.s0 + piece * (k + 0.5);
      for (int i = 0; i < 8; ++i) {
        const double s = centre + 0.5 * piece * (i < 4 ? -kNode[i] : kNode[i - 4]);
        const D3 d = add(a, scale(ab, s));
        const double r2 = ddot(d, d);
        if (!(r2 > 0)) continue;
        sum += kWeight[i % 4] * lobe.density(scale(d, 1 / std::sqrt(r2))) / r2;
      }
    }
    return sum * 0.5 * piece * length_;
  }
  bool intersect(Vec3, Vec3, Vec3&, double&) const override { return false; }
  double apparent_size(Vec3 x, Vec3 n) const override {
    Vec3 a = normalize(light_.a - x), b = normalize(light_.b - x);
    if (dot(a, n) <= 0 && dot(b, n) <= 0) return 0;
    return std::atan2(double(length(cross(a, b))), double(dot(a, b))) / kPi;
  }
  double extent(const ParamRect& p, int axis) const override {
    return axis == 0 ? (p.s1 - p.s0) * length_ : 0.0;
  }
  // Equal angle: the split direction bisects the angle the segment subtends at x.
  double even_split(Vec3 x, Vec3, const ParamRect& patch, int) const override {
    const double lo = patch.s0, hi = patch.s1, mid = 0.5 * (lo + hi);
    Vec3 a = normalize(point(lo, 0) - x), b = normalize(point(hi, 0) - x);
    Vec3 bisector = a + b;
    Vec3 ab = point(hi, 0) - point(lo, 0);
    // Intersect the ray x + u*bisector with the segment's line: solve in the plane of x, a, b.
    Vec3 pa = point(lo, 0) - x;
    Vec3 plane = cross(bisector, ab);
    double denom = dot(plane, plane);
    if (!(denom > 1e-30)) return mid;
    // Parameter along the segment where it meets the bisector.
    double w = -double(dot(cross(bisector, pa), plane)) / denom;
    double s = lo + w * (hi - lo);
    return (s > lo && s < hi) ? s : mid;
  }
  // Uniform by length at u: g = length * cos_x / r^2.
  LightSample sample(Vec3 x, Vec3 n, float u, float) const override {
    LightSample ls;
    Vec3 ab = light_.b - light_.a;
    ls.point = light_.a + ab * u;
    Vec3 d = ls.point - x;
    float r2 = dot(d, d);
    float cos_x = dot(n, d);  // * r
    if (cos_x > 0 && r2 > 0) ls.geometry = length(ab) * cos_x / (r2 * std::sqrt(r2));
    return ls;
  }

 private:
  const LinearLight& light_;
  double length_;
};

}  // namespace

const char* type_name(const LinearLight&) {
  return "linear";
}

std::string defect(const LinearLight& l) {
  if (!is_valid_point(l.a) || !is_valid_point(l.b)) return kBadCoordinates;
  if (!is_valid_radiance(l.intensity)) return "intensity must be finite and within [0, 1e30]";
  if (!(l.length() > 0)) return "zero-length linear light (a equals b)";
  return {};
}

Vec3 unoccluded_irradiance(const LinearLight& light, Vec3 x, Vec3 n) {
  return linear_irradiance(light, x, n);
}

std::unique_ptr<LightModel> make_model(const LinearLight& light) {
  return std::make_unique<LinearModel>(light);
}

std::vector<LightProperty> describe(const LinearLight& light) {
  return {{"a", {light.a}},
          {"b", {light.b}},
          {"length", {}, false, light.length()},
          {"intensity", {light.intensity}}};
}

std::vector<const char*> scene_type_names(Type<LinearLight>) {
  return {"linear"};
}

std::optional<LinearLight> read(Type<LinearLight>, const std::string& type, const LightFields& f) {
  if (type != "linear") return std::nullopt;
  f.allow_only({"type", "a", "b", "intensity"});
  LinearLight light{f.point("a"), f.point("b"), {1, 1, 1}};
  if (f.has("intensity")) light.intensity = f.colour("intensity");
  if (std::string d = defect(light); !d.empty()) f.fail("b", d);
  return light;
}

}  // namespace lights
}  // namespace penumbra
