// The polygon light (a triangle when it has three vertices): planar, convex, emitting from the
// side its vertices wind counter-clockwise around. Everything Penumbra knows of it: checks,
// closed form, patches, sampling, scene-file spelling.
//
// Patches: radial s from the centroid c to the boundary and t around the boundary, point =
// c + s * (q(t) - c). t is spread over the edges by the areas of their fan triangles, so the
// area density is uniform in t (and 2 * area * s in s). A patch is then exactly a polygon: two
// radial edges and two scaled copies of the boundary between them, so its form factor is exact.

#include <algorithm>
#include <cmath>

#include "../shading/glossy_lobe.h"
#include "form_factor.h"
#include "light_model.h"
#include "penumbra/irradiance.h"

namespace penumbra {
namespace {

// Twice the vector area of a polygon (Newell): its length is twice the area, its direction the
// normal of the counter-clockwise side.
Vec3 vector_area2(const std::vector<Vec3>& v) {
  Vec3 sum{};
  for (size_t i = 0; i < v.size(); ++i) sum += cross(v[i] - v[0], v[(i + 1) % v.size()] - v[0]);
  return sum;
}

}  // namespace

Vec3 PolygonLight::normal() const {
  return normalize(vector_area2(vertices));
}

float PolygonLight::area() const {
  return 0.5f * length(vector_area2(vertices));
}

Vec3 PolygonLight::centroid() const {
  // Area-weighted centroids of the fan triangles.
  Vec3 sum{};
  float total = 0;
  const Vec3 n = vector_area2(vertices);
  for (size_t i = 1; i + 1 < vertices.size(); ++i) {
    const float a = dot(cross(vertices[i] - vertices[0], vertices[i + 1] - vertices[0]), n);
    sum += (vertices[0] + vertices[i] + vertices[i + 1]) * (a / 3.0f);
    total += a;
  }
  return total > 0 ? sum / total : vertices.empty() ? Vec3{} : vertices[0];
}

double polygon_light_form_factor(const PolygonLight& light, Vec3 x, Vec3 n) {
  if (light.vertices.size() < 3 || dot(x - light.vertices[0], light.normal()) <= 0) return 0;
  return polygon_form_factor(x, n, light.vertices);
}

Vec3 polygon_irradiance(const PolygonLight& light, Vec3 x, Vec3 n) {
  return light.radiance * float(kPi * polygon_light_form_factor(light, x, n));
}

namespace lights {
namespace {

class PolygonModel final : public LightModelOf<PolygonModel> {
 public:
  using LightModel::sample;
  explicit PolygonModel(const PolygonLight& light)
      : LightModelOf(light.radiance * float(kPi), light.radiance, /*polar=*/true),
        light_(light),
        normal_(light.normal()),
        centre_(light.centroid()),
        area_(light.area()),
        sample_area_(light.area()) {
    const std::vector<Vec3>& v = light.vertices;
    const size_t n = v.size();
    edge_t_.assign(n + 1, 0.0);
    double radius = 0, perimeter = 0;
    for (size_t i = 0; i < n; ++i) {
      const Vec3 a = v[i], b = v[(i + 1) % n];
      const double wedge = 0.5 * double(dot(cross(a - centre_, b - centre_), normal_));
      edge_t_[i + 1] = edge_t_[i] + std::max(0.0, wedge);
      radius += double(length(a - centre_)) / double(n);
      perimeter += double(length(b - a));
    }
    for (double& t : edge_t_) t /= edge_t_[n] > 0 ? edge_t_[n] : 1.0;
    edge_t_[n] = 1.0;
    mean_radius_ = radius;
    perimeter_ = perimeter;
  }

  ParamDomain domain() const override { return {2}; }
  Vec3 point(double s, double t) const override {
    return centre_ + (boundary(t) - centre_) * float(s);
  }
  std::vector<Vec3> hull() const override { return light_.vertices; }
  double factor(Vec3 x, Vec3 n, const ParamRect& p) const override {
    if (dot(x - centre_, normal_) <= 0) return 0;  // behind the emitting side
    thread_local std::vector<Vec3> poly;
    outline(p, poly);
    return polygon_form_factor(x, n, poly);
  }
  double lobe_share(const shading::GlossyLobe& lobe, Vec3 x, const ParamRect& p) const override {
    if (dot(x - centre_, normal_) <= 0) return 0;
    thread_local std::vector<Vec3> poly;
    outline(p, poly);
    D3 rel[kMaxFormFactorVertices];
    const int count = int(std::min<size_t>(poly.size(), kMaxFormFactorVertices - 2));
    for (int i = 0; i < count; ++i) rel[i] = sub(to_d(poly[size_t(i)]), to_d(x));
    return lobe.share(rel, count);
  }
  bool intersect(Vec3 x, Vec3 d, Vec3& point, double& pdf) const override {
    const double facing = double(dot(d, normal_));
    if (!(facing < 0)) return false;
    const double t = double(dot(centre_ - x, normal_)) / facing;
    if (!(t > 0)) return false;
    const Vec3 y = x + d * float(t);
    const std::vector<Vec3>& v = light_.vertices;
    for (size_t i = 0; i < v.size(); ++i)
      if (dot(cross(v[(i + 1) % v.size()] - v[i], y - v[i]), normal_) < 0) return false;
    point = y;
    pdf = t * t / (area_ * -facing);
    return true;
  }
  double apparent_size(Vec3 x, Vec3 n) const override {
    return polygon_light_form_factor(light_, x, n);
  }
  double extent(const ParamRect& p, int axis) const override {
    if (axis == 0) return (p.s1 - p.s0) * mean_radius_;
    // Around a polygon, the patch is as long as the boundary it spans, scaled to its radius.
    return (p.t1 - p.t0) * perimeter_ * (0.5 * (p.s0 + p.s1));
  }
  double patch_area(const ParamRect& p) const override {
    return area_ * (p.s1 * p.s1 - p.s0 * p.s0) * (p.t1 - p.t0);
  }
  Vec3 normal() const override { return normal_; }
  // Uniform by area at (u, v) through the parameterisation (t = u around the boundary,
  // s = sqrt(v) out from the centroid): g = area * cos_x * cos_light / r^2.
  LightSample sample(Vec3 x, Vec3 n, float u, float v) const override {
    LightSample ls;
    ls.point = point(std::sqrt(double(v)), double(u));
    Vec3 d = ls.point - x;
    float r2 = dot(d, d);
    float cos_x = dot(n, d);         // * r
    float cos_l = -dot(normal_, d);  // * r
    if (cos_x > 0 && cos_l > 0 && r2 > 0) ls.geometry = sample_area_ * cos_x * cos_l / (r2 * r2);
    return ls;
  }

 private:
  // q(t): the boundary point at t.
  Vec3 boundary(double t) const {
    const std::vector<Vec3>& v = light_.vertices;
    const size_t n = v.size();
    // The edge holding t: edge_t_ is sorted, n <= 16.
    size_t i = size_t(std::upper_bound(edge_t_.begin(), edge_t_.end(), t) - edge_t_.begin());
    i = std::clamp<size_t>(i, 1, n) - 1;
    const double span = edge_t_[i + 1] - edge_t_[i];
    const double w = span > 0 ? (t - edge_t_[i]) / span : 0.0;
    return v[i] + (v[(i + 1) % n] - v[i]) * float(w);
  }
  // The patch's outline: the outer boundary from t0 to t1 through the vertices between, then
  // the inner one back (a single point, the centre, when s0 = 0). Counter-clockwise like the
  // polygon.
  void outline(const ParamRect& p, std::vector<Vec3>& out) const {
    out.clear();
    std::vector<double> ts{p.t0};
    for (double t : edge_t_)
      if (t > p.t0 && t < p.t1) ts.push_back(t);
    ts.push_back(p.t1);
    for (double t : ts) out.push_back(point(p.s1, t));
    if (p.s0 <= 0) {
      out.push_back(centre_);
    } else {
      for (auto it = ts.rbegin(); it != ts.rend(); ++it) out.push_back(point(p.s0, *it));
    }
  }

  const PolygonLight& light_;
  Vec3 normal_, centre_;
  double area_;
  float sample_area_;
  double mean_radius_ = 0, perimeter_ = 0;
  std::vector<double> edge_t_;  // t at each vertex, 0 .. 1
};

}  // namespace

const char* type_name(const PolygonLight& light) {
  return light.vertices.size() == 3 ? "triangle" : "polygon";
}

std::string defect(const PolygonLight& p) {
  const size_t n = p.vertices.size();
  if (n < 3 || n > PolygonLight::kMaxVertices)
    return "a polygon light needs 3 to " + std::to_string(PolygonLight::kMaxVertices) +
           " vertices, not " + std::to_string(n);
  for (Vec3 v : p.vertices)
    if (!is_valid_point(v)) return kBadCoordinates;
  if (!is_valid_radiance(p.radiance)) return "radiance must be finite and within [0, 1e30]";
  float size = 0;
  for (Vec3 v : p.vertices) size = std::max(size, length(v - p.vertices[0]));
  const Vec3 area2 = vector_area2(p.vertices);
  if (!(size > 0) || !(length(area2) > 1e-10f * size * size))
    return "zero-area polygon light (its vertices are collinear)";
  const Vec3 normal = normalize(area2);
  for (Vec3 v : p.vertices)
    if (std::fabs(dot(v - p.vertices[0], normal)) > 1e-4f * size)
      return "polygon light is not planar";
  for (size_t i = 0; i < n; ++i) {
    const Vec3 a = p.vertices[i], b = p.vertices[(i + 1) % n], c = p.vertices[(i + 2) % n];
    if (dot(cross(b - a, c - b), normal) < -1e-6f * size * size)
      return "polygon light is not convex (or its vertices are not in order around it)";
  }
  return {};
}

Vec3 unoccluded_irradiance(const PolygonLight& light, Vec3 x, Vec3 n) {
  return polygon_irradiance(light, x, n);
}

std::unique_ptr<LightModel> make_model(const PolygonLight& light) {
  return std::make_unique<PolygonModel>(light);
}

std::vector<LightProperty> describe(const PolygonLight& light) {
  return {{"vertices", light.vertices, true},
          {"area", {}, false, light.area()},
          {"radiance", {light.radiance}}};
}

std::vector<const char*> scene_type_names(Type<PolygonLight>) {
  return {"triangle", "polygon"};
}

std::optional<PolygonLight> read(Type<PolygonLight>, const std::string& type,
                                 const LightFields& f) {
  if (type != "triangle" && type != "polygon") return std::nullopt;
  f.allow_only({"type", "vertices", "radiance", "visible"});
  PolygonLight light;
  light.vertices = f.points("vertices");
  if (type == "triangle" && light.vertices.size() != 3)
    f.fail("vertices", "a triangle light needs exactly 3 vertices, not " +
                           std::to_string(light.vertices.size()));
  if (f.has("radiance")) light.radiance = f.colour("radiance");
  if (f.has("visible")) light.visible = f.flag("visible");
  if (std::string d = defect(light); !d.empty()) f.fail("vertices", d);
  return light;
}

}  // namespace lights
}  // namespace penumbra
