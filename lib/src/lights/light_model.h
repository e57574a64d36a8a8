#pragma once
// A light as the integrators see it, and the list of what every light type provides.
//
// Each light type lives in one file (rect.cpp, linear.cpp, polygon.cpp): its defect checks, its
// closed form, its parameterisation into patches, its sampler, its description and how a scene
// file spells it. The Light variant in penumbra/light.h is the list of types; the operations below
// are reached with std::visit, so a type that lacks one of them does not compile. Adding a light
// type: docs/DESIGN.md, "How to add a light type".
//
// Lights never trace rays: the integrator decides visibility.
//
// Parameter domains of LightModel:
//  - rect: [0,1]^2, corner + s*edge_u + t*edge_v; a patch is a parallelogram.
//  - polygon (and triangle): [0,1]^2, radial s from the centroid c to the boundary and t around
//    the boundary, point = c + s * (q(t) - c); a patch is exactly a polygon.
//  - line: [0,1], a + s*(b-a) (t is ignored).

#include <array>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "penumbra/light.h"

namespace penumbra::shading {
class GlossyLobe;
}

namespace penumbra::lights {

/// A rectangle of the parameter domain (lines ignore t).
struct ParamRect {
  double s0 = 0, s1 = 1, t0 = 0, t1 = 1;
};

/// A point on the emitter and the geometric factor g such that emission * g is an unbiased
/// estimate of the light's unoccluded irradiance at (x, n) when the point is visible (uniform
/// sampling by area or length).
struct LightSample {
  Vec3 point;
  float geometry = 0;  ///< 0 when the point is behind x's horizon or x is behind the light
};

/// The parameter domain a light's patches tile, as the integrators walk it: the segment [0, 1]
/// (a line: one axis, s) or the square [0, 1]^2 (a rect or a polygon: s and t). Where an
/// estimator's steps differ between the two (a patch's lattice rows, the axes it splits along, a
/// sample's t, how lattice pairs are shared), it asks this rather than the light's type.
struct ParamDomain {
  int axes = 2;  ///< 1 or 2
  bool has_axis(int axis) const { return axis < axes; }
  /// Rows of a patch's lattice of `lattice` points a side: along t only on the square.
  int rows(int lattice) const { return has_axis(1) ? lattice : 1; }
  /// The points of such a lattice.
  int samples(int lattice) const { return lattice * rows(lattice); }
  /// A t as the domain has it: 0 on the segment.
  double t(double value) const { return has_axis(1) ? value : 0.0; }
  /// Whether t lies in r's range of t (always, on the segment).
  bool covers_t(const ParamRect& r, double t) const {
    return !has_axis(1) || (t >= r.t0 && t <= r.t1);
  }
  /// The share of a pair of adjacent lattice points each patch that has it counts: on the
  /// square an interior pair belongs to two patches, on the segment to one.
  float pair_share() const { return has_axis(1) ? 0.5f : 1.0f; }
};

/// One light, ready for the integrators: built once per render, evaluated per point and patch.
class LightModel {
 public:
  virtual ~LightModel() = default;

  /// Rects and polygons: the square of two parameters; lines: the segment of one.
  virtual ParamDomain domain() const = 0;
  /// Whether the light has an area (two parameters), for what only counts dimensions.
  bool is_area() const { return domain().axes == 2; }
  /// The point of the light at parameters (s, t).
  virtual Vec3 point(double s, double t) const = 0;
  /// Points whose convex hull holds the whole light (its corners, ends or vertices): what a
  /// shaft from a receiver to the light is built on.
  virtual std::vector<Vec3> hull() const = 0;
  /// The same light point always has the same parameters: a light parametrised in polar form
  /// (s the share of the radius, t the angle: polygons) has one centre for every t and its seam
  /// at t = 0 and 1, which would otherwise be sampled twice. Not virtual: it is asked for every
  /// corner of every patch of every packet.
  std::array<double, 2> canonical(double s, double t) const {
    if (polar_) {
      if (s == 0) return {0, 0};
      if (t == 1) return {s, 0};
    }
    return {s, t};
  }
  /// The unoccluded factor of a patch at (x, n): form factor for areas, the line integral G for
  /// lines. Irradiance = factor * irradiance_scale().
  virtual double factor(Vec3 x, Vec3 n, const ParamRect& p) const = 0;
  /// The share of a glossy lobe (shading/glossy_lobe.h) the patch carries from x: the lobe's
  /// linearly transformed cosine integrated over the patch's polygon (areas; 0 behind the
  /// light), or along the segment per unit length (lines, by Gauss-Legendre quadrature). The
  /// patch's specular radiance is emission() * lobe.weight() * lobe_share.
  virtual double lobe_share(const shading::GlossyLobe& lobe, Vec3 x, const ParamRect& p) const = 0;
  /// Where the ray from x along the unit direction d meets the light's emitting side, and the
  /// density per solid angle with which sample() picks that point; false where it misses
  /// (a line always: it has no area to hit). Brute force's BSDF samples ask it.
  virtual bool intersect(Vec3 x, Vec3 d, Vec3& point, double& solid_angle_pdf) const = 0;
  /// Converts a factor to RGB irradiance: pi * radiance (areas) or intensity (lines).
  Vec3 irradiance_scale() const { return scale_; }
  /// The emission that multiplies LightSample::geometry: radiance (areas), intensity (lines).
  Vec3 emission() const { return emission_; }
  /// How big the whole light looks from (x, n), dimensionless: the form factor for areas, the
  /// subtended angle over pi for lines. Drives the illumination threshold.
  virtual double apparent_size(Vec3 x, Vec3 n) const = 0;
  /// World length of a patch along parameter axis 0 (s) or 1 (t), for splitting the longer way.
  virtual double extent(const ParamRect& p, int axis) const = 0;
  /// Area of a patch, and the light's normal (areas): for the small-patch approximation.
  virtual double patch_area(const ParamRect&) const { return 0; }
  virtual Vec3 normal() const { return {}; }
  /// Where to split [lo, hi] of `patch` along s (axis 0) or t (axis 1) so that (x, n) sees the
  /// halves evenly. Areas: equal form factor (the default); lines override it with equal angle.
  virtual double even_split(Vec3 x, Vec3 n, const ParamRect& patch, int axis) const;
  /// A sample of the light from a 2-D point (u, v) in [0,1)^2 (lines use only u).
  virtual LightSample sample(Vec3 x, Vec3 n, float u, float v) const = 0;
  /// factor(), but by the point-to-patch approximation at the patch's centre where the patch is
  /// small (diagonal under 5% of its distance) and wholly above x's horizon: relative error of
  /// order (size/distance)^2, about 0.25% at the cut-off, for a tenth of the exact contour
  /// integral's cost (LightModelOf implements it).
  virtual double approximate_factor(Vec3 x, Vec3 n, const ParamRect& p) const = 0;
  /// `count` samples at once, out[i] from (u[i], v[i]): what the Monte Carlo loops call, so that
  /// a chunk of samples costs one virtual call (LightModelOf implements it).
  virtual void sample(Vec3 x, Vec3 n, const float* u, const float* v, int count,
                      LightSample* out) const = 0;

 protected:
  LightModel(Vec3 irradiance_scale, Vec3 emission, bool polar = false)
      : scale_(irradiance_scale), emission_(emission), polar_(polar) {}

 private:
  Vec3 scale_, emission_;
  bool polar_;
};

/// The base of a light type's model: implements the batch sampler with the type's own
/// sample(), called directly (Model is final), so the loop inlines it.
template <class Model>
class LightModelOf : public LightModel {
 public:
  using LightModel::LightModel;
  using LightModel::sample;
  void sample(Vec3 x, Vec3 n, const float* u, const float* v, int count,
              LightSample* out) const final {
    const Model& model = static_cast<const Model&>(*this);
    for (int i = 0; i < count; ++i) out[i] = model.Model::sample(x, n, u[i], v[i]);
  }
  double approximate_factor(Vec3 x, Vec3 n, const ParamRect& r) const final {
    const Model& m = static_cast<const Model&>(*this);
    if (m.Model::domain().axes == 2) {
      const double ds = m.Model::extent(r, 0), dt = m.Model::extent(r, 1);
      const Vec3 c = m.Model::point(0.5 * (r.s0 + r.s1), 0.5 * (r.t0 + r.t1));
      const Vec3 d = c - x;
      const double d2 = dot(d, d);
      if ((ds * ds + dt * dt) < 0.0025 * d2) {
        const double cos_x = dot(n, d), cos_l = -dot(m.Model::normal(), d);
        bool corners_above = true;
        for (double s : {r.s0, r.s1})
          for (double t : {r.t0, r.t1}) corners_above &= dot(n, m.Model::point(s, t) - x) > 0;
        if (corners_above && cos_l > 0)
          return cos_x * cos_l * m.Model::patch_area(r) / (kPi * d2 * d2);
      }
    }
    return m.Model::factor(x, n, r);
  }
};

/// The fields of one light in a scene file, as that file's reader offers them. Accessors of a
/// missing required key, or of a value of the wrong kind, fail naming the key.
class LightFields {
 public:
  virtual ~LightFields() = default;
  /// Fails on any key but these.
  virtual void allow_only(std::initializer_list<const char*> keys) const = 0;
  virtual bool has(const char* key) const = 0;
  virtual Vec3 point(const char* key) const = 0;
  /// A colour, every component finite and >= 0.
  virtual Vec3 colour(const char* key) const = 0;
  virtual std::vector<Vec3> points(const char* key) const = 0;
  virtual bool flag(const char* key) const = 0;
  [[noreturn]] virtual void fail(const char* key, const std::string& what) const = 0;
};

/// The defect of a light with a coordinate that is not a valid point (is_valid_point).
constexpr const char* kBadCoordinates = "coordinates must be finite and within +-1e17";

/// Tags a light type where no light value is at hand (reading one).
template <class L>
struct Type {};

// The operations every light type defines in its own file, declared once per type. A Light
// alternative without this line (or without their definitions) does not build.
#define PENUMBRA_LIGHT_TYPE(L)                                \
  const char* type_name(const L& light);                      \
  std::string defect(const L& light);                         \
  Vec3 unoccluded_irradiance(const L& light, Vec3 x, Vec3 n); \
  std::unique_ptr<LightModel> make_model(const L& light);     \
  std::vector<LightProperty> describe(const L& light);        \
  std::vector<const char*> scene_type_names(Type<L>);         \
  std::optional<L> read(Type<L>, const std::string& scene_type, const LightFields& fields);

PENUMBRA_LIGHT_TYPE(RectLight)
PENUMBRA_LIGHT_TYPE(LinearLight)
PENUMBRA_LIGHT_TYPE(PolygonLight)

/// The model of any light; it refers to `light`, which must outlive it.
std::unique_ptr<LightModel> make_light_model(const Light& light);

/// Every type name scene files may use, in the order of the Light variant.
std::vector<std::string> scene_light_types();

/// The light a scene file's `scene_type` ("rect", "triangle", ...) and fields describe, checked
/// (a defect fails naming the field at fault); nullopt when no light type has that name.
std::optional<Light> read_light(const std::string& scene_type, const LightFields& fields);

}  // namespace penumbra::lights
