// Closed forms of unoccluded illumination shared by the polygonal lights: the horizon clip and
// Lambert's contour integral (docs/DESIGN.md, "Closed forms").

#include "form_factor.h"

#include <cmath>

#include "penumbra/irradiance.h"
#include "penumbra/light.h"

namespace penumbra {
namespace lights {
namespace {

// One edge's term of Lambert's contour integral, between the unit directions a and b.
double edge_term(D3 a, D3 b, D3 n) {
  const D3 c = dcross(a, b);
  const double s = dlen(c);
  if (s <= 0) return 0;
  // atan2 keeps the angle accurate for tiny edges, where acos loses all digits.
  return std::atan2(s, ddot(a, b)) * ddot(n, c) / s;
}

// Lambert's contour integral over a polygon given relative to x (x at the origin), already
// clipped to the upper hemisphere of n. Returns the signed sum; |sum| / (2 pi) is the form factor.
double contour_sum(const D3* v, int count, D3 n) {
  double sum = 0;
  for (int i = 0; i < count; ++i) {
    D3 a = v[i], b = v[(i + 1) % count];
    double la = dlen(a), lb = dlen(b);
    if (la <= 0 || lb <= 0) continue;
    sum += edge_term(scale(a, 1 / la), scale(b, 1 / lb), n);
  }
  return sum;
}

}  // namespace

int clip_to_hemisphere(const D3* in, int count, D3 n, D3* out) {
  int m = 0;
  for (int i = 0; i < count; ++i) {
    D3 a = in[i], b = in[(i + 1) % count];
    double da = ddot(a, n), db = ddot(b, n);
    if (da >= 0) out[m++] = a;
    if ((da >= 0) != (db >= 0)) {
      double t = da / (da - db);
      out[m++] = add(a, scale(sub(b, a), t));
    }
  }
  return m;
}

double contour_sum_above(const D3* rel, int count, D3 n) {
  D3 unit[kMaxFormFactorVertices];
  for (int i = 0; i < count; ++i) {
    const double l = dlen(rel[i]);
    unit[i] = l > 0 ? scale(rel[i], 1 / l) : rel[i];
  }
  double sum = 0;
  for (int i = 0; i < count; ++i) sum += edge_term(unit[i], unit[(i + 1) % count], n);
  return sum;
}

double form_factor_relative(const D3* rel, int count, D3 n) {
  D3 clipped[kMaxFormFactorVertices + 1];
  int m = clip_to_hemisphere(rel, count, n, clipped);
  if (m < 3) return 0;
  return std::fabs(contour_sum(clipped, m, n)) / (2 * kPi);
}

}  // namespace lights

double polygon_form_factor(Vec3 x, Vec3 n, const std::vector<Vec3>& vertices) {
  using namespace lights;
  if (vertices.size() < 3 || vertices.size() > size_t(kMaxFormFactorVertices)) return 0;
  D3 rel[kMaxFormFactorVertices];
  D3 dx = to_d(x);
  for (size_t i = 0; i < vertices.size(); ++i) rel[i] = sub(to_d(vertices[i]), dx);
  return form_factor_relative(rel, int(vertices.size()), to_d(n));
}

}  // namespace penumbra
