#include "penumbra/light.h"

#include <cmath>

namespace penumbra {
namespace {

bool finite_nonnegative(Vec3 c) {
  return is_finite(c) && c.x >= 0 && c.y >= 0 && c.z >= 0;
}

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

const char* light_type_name(const Light& light) {
  if (std::holds_alternative<RectLight>(light)) return "rect";
  if (std::holds_alternative<LinearLight>(light)) return "linear";
  return std::get<PolygonLight>(light).vertices.size() == 3 ? "triangle" : "polygon";
}

std::string light_defect(const Light& light) {
  if (auto* r = std::get_if<RectLight>(&light)) {
    if (!is_finite(r->corner) || !is_finite(r->edge_u) || !is_finite(r->edge_v))
      return "non-finite coordinates";
    if (!finite_nonnegative(r->radiance)) return "radiance must be finite and non-negative";
    const float scale = std::max(length(r->edge_u), length(r->edge_v));
    if (!(scale > 0) || !(r->area() > 1e-10f * scale * scale))
      return "zero-area rect light (edge_u and edge_v are zero or parallel)";
    return {};
  }
  if (auto* l = std::get_if<LinearLight>(&light)) {
    if (!is_finite(l->a) || !is_finite(l->b)) return "non-finite coordinates";
    if (!finite_nonnegative(l->intensity)) return "intensity must be finite and non-negative";
    if (!(l->length() > 0)) return "zero-length linear light (a equals b)";
    return {};
  }
  const PolygonLight& p = std::get<PolygonLight>(light);
  const size_t n = p.vertices.size();
  if (n < 3 || n > PolygonLight::kMaxVertices)
    return "a polygon light needs 3 to " + std::to_string(PolygonLight::kMaxVertices) +
           " vertices, not " + std::to_string(n);
  for (Vec3 v : p.vertices)
    if (!is_finite(v)) return "non-finite coordinates";
  if (!finite_nonnegative(p.radiance)) return "radiance must be finite and non-negative";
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

}  // namespace penumbra
