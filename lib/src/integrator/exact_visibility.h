#pragma once
// Exact visibility of one light from one point: the part of a polygonal light (rect, triangle,
// polygon) or of a linear light that none of a list of triangles hides, and the light that part
// gives, by the light's own closed form. No samples: no noise, no bands, whatever the shadow's
// shape. (The visible region as a polygon and its form factor by the contour integral: issue
// #36's step beyond "Soft shadow volumes for ray tracing", Laine et al. 2005, which evaluates the
// same region at samples.)
//
// Polygonal lights. A triangle can stand on a shadow ray from the origin o to the light only
// between the light's plane and the plane through o parallel to it; each triangle is clipped to
// that slab and projected from o onto the light's plane, where its shadow is a convex polygon.
// The light, first cut by the point's horizon plane (ShadingPoint::horizon_*: what lies below it
// is blocked without a ray), is kept as a list of convex pieces; a shadow cuts each piece it
// overlaps into at most one convex piece per edge of the shadow that lies outside it. The
// pieces' form factors (Lambert's contour integral, seen from the point's position with its
// normal) add up to the visible part's.
//
// Linear lights. The rays from o to the segment sweep a triangle; a triangle crossing its plane
// hides the interval of the segment behind the stretch where it crosses. The segment less the
// union of those intervals (and of the part below the horizon) is a list of intervals, each by
// the line's closed form (LightModel::factor).
//
// Rays end where the sampled estimators' end (ray_batch.h: 1e-4 of the way short of the light),
// so exact and sampled agree on what touches the light. The list must hold every triangle that
// can block (a shaft's candidates: shaft.h); more only cost time.

#include <vector>

#include "../backend/triangle_list.h"
#include "../lights/light_model.h"
#include "../shading/glossy_lobe.h"
#include "direct_light_estimator.h"

namespace penumbra::integrator {

/// What exact_visibility found.
struct ExactVisibility {
  double factor = 0;    ///< the visible part's factor (LightModel::factor's units)
  bool solved = false;  ///< false: the pieces grew past kMaxExactPieces; sample instead
  int pieces = 0;       ///< the visible pieces (polygons or intervals) at the end
  int shadows = 0;      ///< triangles that cast a shadow on the light
  /// With a glossy lobe: the visible part's share of it, each piece by its own closed form
  /// (LightModel::lobe_share); -1 without one.
  double lobe = -1;
};

/// Past this many visible pieces a light's region is given up (a dense mesh's fine shadow).
constexpr int kMaxExactPieces = 512;

/// The visible factor of `light` at `p` with `triangles` the only possible occluders; `hull`
/// is light.hull(), which callers that solve many points keep.
/// `lobe`, when given, is the point's glossy lobe, whose visible share is found too.
ExactVisibility exact_visibility(const lights::LightModel& light, const std::vector<Vec3>& hull,
                                 const ShadingPoint& p, const backend::TriangleList& triangles,
                                 const shading::GlossyLobe* lobe = nullptr);
inline ExactVisibility exact_visibility(const lights::LightModel& light, const ShadingPoint& p,
                                        const backend::TriangleList& triangles) {
  return exact_visibility(light, light.hull(), p, triangles);
}

}  // namespace penumbra::integrator
