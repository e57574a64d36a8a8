// The rect light: a parallelogram emitting from its front side, cross(edge_u, edge_v).
// Everything Penumbra knows of it: checks, closed form, patches, sampling, scene-file spelling.

#include <algorithm>

#include "../shading/glossy_lobe.h"
#include "form_factor.h"
#include "light_model.h"
#include "penumbra/irradiance.h"

namespace penumbra {
namespace {

// Whether x sees the emitting (front) side of a rect light.
bool sees_front(const RectLight& light, Vec3 x) {
  return dot(x - light.corner, cross(light.edge_u, light.edge_v)) > 0;
}

}  // namespace

double rect_patch_form_factor(const RectLight& light, Vec3 x, Vec3 n, double s0, double s1,
                              double t0, double t1) {
  using namespace lights;
  if (!sees_front(light, x)) return 0;
  D3 c = sub(to_d(light.corner), to_d(x)), eu = to_d(light.edge_u), ev = to_d(light.edge_v);
  D3 rel[4] = {add(c, add(scale(eu, s0), scale(ev, t0))), add(c, add(scale(eu, s1), scale(ev, t0))),
               add(c, add(scale(eu, s1), scale(ev, t1))),
               add(c, add(scale(eu, s0), scale(ev, t1)))};
  return form_factor_relative(rel, 4, to_d(n));
}

double rect_form_factor(const RectLight& light, Vec3 x, Vec3 n) {
  return rect_patch_form_factor(light, x, n, 0, 1, 0, 1);
}

Vec3 rect_irradiance(const RectLight& light, Vec3 x, Vec3 n) {
  return light.radiance * float(kPi * rect_form_factor(light, x, n));
}

namespace lights {
namespace {

class RectModel final : public LightModelOf<RectModel> {
 public:
  using LightModel::sample;
  explicit RectModel(const RectLight& light)
      : LightModelOf(light.radiance * float(kPi), light.radiance),
        light_(light),
        length_u_(length(light.edge_u)),
        length_v_(length(light.edge_v)),
        area_(light.area()),
        normal_(light.normal()) {}

  ParamDomain domain() const override { return {2}; }
  Vec3 point(double s, double t) const override {
    return light_.corner + light_.edge_u * float(s) + light_.edge_v * float(t);
  }
  std::vector<Vec3> hull() const override {
    return {point(0, 0), point(1, 0), point(1, 1), point(0, 1)};
  }
  double factor(Vec3 x, Vec3 n, const ParamRect& p) const override {
    return rect_patch_form_factor(light_, x, n, p.s0, p.s1, p.t0, p.t1);
  }
  double lobe_share(const shading::GlossyLobe& lobe, Vec3 x, const ParamRect& p) const override {
    if (!sees_front(light_, x)) return 0;
    const D3 c = sub(to_d(light_.corner), to_d(x)), eu = to_d(light_.edge_u),
             ev = to_d(light_.edge_v);
    const D3 rel[4] = {add(c, add(scale(eu, p.s0), scale(ev, p.t0))),
                       add(c, add(scale(eu, p.s1), scale(ev, p.t0))),
                       add(c, add(scale(eu, p.s1), scale(ev, p.t1))),
                       add(c, add(scale(eu, p.s0), scale(ev, p.t1)))};
    return lobe.share(rel, 4);
  }
  bool intersect(Vec3 x, Vec3 d, Vec3& point, double& pdf) const override {
    const D3 N = dcross(to_d(light_.edge_u), to_d(light_.edge_v)), dir = to_d(d);
    const double facing = ddot(dir, N);  // < 0: towards the emitting side
    if (!(facing < 0)) return false;
    const D3 c = to_d(light_.corner), o = to_d(x);
    const double t = ddot(sub(c, o), N) / facing;
    if (!(t > 0)) return false;
    const D3 rel = sub(add(o, scale(dir, t)), c);
    const double n2 = ddot(N, N);
    const double s = ddot(dcross(rel, to_d(light_.edge_v)), N) / n2;
    const double v = ddot(dcross(to_d(light_.edge_u), rel), N) / n2;
    if (s < 0 || s > 1 || v < 0 || v > 1) return false;
    point = this->point(s, v);
    pdf = t * t / (area_ * (-facing / std::sqrt(n2)));
    return true;
  }
  double apparent_size(Vec3 x, Vec3 n) const override { return rect_form_factor(light_, x, n); }
  double extent(const ParamRect& p, int axis) const override {
    return axis == 0 ? (p.s1 - p.s0) * length_u_ : (p.t1 - p.t0) * length_v_;
  }
  double patch_area(const ParamRect& p) const override {
    return area_ * (p.s1 - p.s0) * (p.t1 - p.t0);
  }
  Vec3 normal() const override { return normal_; }
  // Uniform by area at (s, t): g = area * cos_x * cos_light / r^2.
  LightSample sample(Vec3 x, Vec3 n, float s, float t) const override {
    LightSample ls;
    ls.point = light_.corner + light_.edge_u * s + light_.edge_v * t;
    Vec3 d = ls.point - x;
    float r2 = dot(d, d);
    Vec3 area_normal = cross(light_.edge_u, light_.edge_v);  // length = area
    float cos_x = dot(n, d);                                 // * r
    float cos_l_area = -dot(area_normal, d);                 // * r * area
    if (cos_x > 0 && cos_l_area > 0 && r2 > 0) ls.geometry = cos_x * cos_l_area / (r2 * r2);
    return ls;
  }

 private:
  const RectLight& light_;
  double length_u_, length_v_, area_;
  Vec3 normal_;
};

}  // namespace

const char* type_name(const RectLight&) {
  return "rect";
}

std::string defect(const RectLight& r) {
  if (!is_valid_point(r.corner) || !is_valid_point(r.edge_u) || !is_valid_point(r.edge_v))
    return kBadCoordinates;
  if (!is_valid_radiance(r.radiance)) return "radiance must be finite and within [0, 1e30]";
  const float scale = std::max(length(r.edge_u), length(r.edge_v));
  if (!(scale > 0) || !(r.area() > 1e-10f * scale * scale))
    return "zero-area rect light (edge_u and edge_v are zero or parallel)";
  return {};
}

Vec3 unoccluded_irradiance(const RectLight& light, Vec3 x, Vec3 n) {
  return rect_irradiance(light, x, n);
}

std::unique_ptr<LightModel> make_model(const RectLight& light) {
  return std::make_unique<RectModel>(light);
}

std::vector<LightProperty> describe(const RectLight& light) {
  return {{"vertices", light.vertices(), true},
          {"area", {}, false, light.area()},
          {"radiance", {light.radiance}}};
}

std::vector<const char*> scene_type_names(Type<RectLight>) {
  return {"rect"};
}

std::optional<RectLight> read(Type<RectLight>, const std::string& type, const LightFields& f) {
  if (type != "rect") return std::nullopt;
  f.allow_only({"type", "corner", "edge_u", "edge_v", "radiance", "visible"});
  RectLight light{f.point("corner"), f.point("edge_u"), f.point("edge_v"), {1, 1, 1}};
  if (f.has("radiance")) light.radiance = f.colour("radiance");
  if (f.has("visible")) light.visible = f.flag("visible");
  if (std::string d = defect(light); !d.empty()) f.fail("edge_v", d);
  return light;
}

}  // namespace lights
}  // namespace penumbra
