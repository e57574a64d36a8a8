#pragma once
// Many lights at the cost of a few: which lights a point solves in full, and how the rest are
// solved (docs/ALGORITHM.md, "Many lights").
//
// Per 4x4 block of points, the light tree (lights/light_tree.h) is cut: lights whose subtree can
// give the block more than `cluster_share` of what the cut's bounds sum to are looked at one by
// one, the rest stay in clusters. Per point:
//  - every light looked at gets its exact unoccluded factor (the closed forms);
//  - ranked by their share of the point's unoccluded total, the leading lights are "major" until
//    the rest hold at most `tail_share` of it; the integrator solves the major ones with its own
//    method (adaptive subdivision, or brute force);
//  - the minor lights are solved one by one at the integrator's coarse setting (default), and
//    each cluster through a representative: its exact unoccluded light, interpolated over the
//    block, times the visible share of its light nearest the cluster's power-weighted centre.
//  - Or, asked for (stochastic_minor, stochastic_clusters), they form an unbiased tail estimated
//    by `tail_samples` picks in proportion to the minor lights' unoccluded shares and the
//    clusters' bounds. The minor lights' unoccluded light is added exactly and only their shadow
//    is sampled: a pick of minor light l (chance P) traces one ray to a uniform point y of it
//    and, when blocked, subtracts emission * g(y) / P. A pick of a cluster descends it to one
//    light (chance P q), adds its closed form / (P q) and subtracts its shadow the same way.
// The split is by shares, never by absolute intensity. With one light there is nothing to choose:
// the selection is off and images are those of the integrator alone.

#include <cstdint>
#include <memory>
#include <vector>

#include "../lights/light_tree.h"
#include "direct_light_estimator.h"
#include "parameter_table.h"

namespace penumbra::integrator {

/// The selection's parameters, a base of each integrator's parameter struct.
struct LightSelectionParams {
  bool light_selection = true;
  /// The largest combined share of a point's unoccluded light left to the minor lights.
  double tail_share = 0.1;
  /// How the minor lights are solved: one by one at the integrator's coarsest setting
  /// (deterministic: the adaptive integrator's four patches and two splits, brute force's
  /// samples / 8), or in the stochastic tail with the clusters.
  bool stochastic_minor = false;
  /// How the clusters of the light tree are solved: as their representative (the cluster's exact
  /// unoccluded light, interpolated over the block, times the visible share of its strongest
  /// light, solved like a minor light), or by picks in the stochastic tail (unbiased).
  bool stochastic_clusters = false;
  /// Picks of the tail per point (each one ray at most).
  int tail_samples = 64;
  /// A subtree of the light tree stays a cluster when its bound is at most this share of the
  /// cut's total bound; 0 looks at every light one by one.
  double cluster_share = 0.002;
};

/// Adds the selection's rows to an integrator's parameter table.
template <class P>
ParameterTable<P> add_light_selection_rows(ParameterTable<P> table) {
  table
      .boolean("light_selection", &P::light_selection,
               "many lights: solve only the lights that matter to a point, estimate the rest")
      .real("tail_share", &P::tail_share, 0, 1,
            "light selection: largest share of a point's light left to the minor lights")
      .choice("minor_lights", static_cast<bool P::*>(&P::stochastic_minor),
              std::vector<std::pair<std::string, bool>>{{"coarse", false}, {"stochastic", true}},
              "light selection: minor lights one by one at the coarsest setting, or sampled "
              "in the stochastic tail")
      .choice("clusters", static_cast<bool P::*>(&P::stochastic_clusters),
              std::vector<std::pair<std::string, bool>>{{"representative", false},
                                                        {"stochastic", true}},
              "light selection: light-tree clusters solved as their strongest light, or "
              "sampled in the stochastic tail")
      .integer("tail_samples", &P::tail_samples, 1, 256,
               "light selection: picks of the tail per point (a shadow ray each)")
      .real("cluster_share", &P::cluster_share, 0, 1,
            "light selection: subtrees of the light tree below this share of the bound stay "
            "unopened clusters");
  return table;
}

/// What the selection counts, named in the estimators' statistics.
enum SelectionCounter {
  kLightsEvaluated,  // points x lights whose closed form was evaluated one by one
  kMajorLights,      // points x lights solved by the integrator's own method
  kMinorLights,      // points x lights solved one by one at the coarsest setting
  kClusters,         // points x clusters solved through their representative
  kTailPicks,        // tail picks of a minor light
  kClusterPicks,     // tail picks of a cluster
  kSelectionCounterCount
};
extern const char* const kSelectionCounterNames[kSelectionCounterCount];

/// A light of a point's tail (cluster < 0) or a cluster of the light tree, with its weight: the
/// light's luminance of unoccluded irradiance, or the cluster's bound at the point.
struct TailCandidate {
  uint32_t light = 0;
  int cluster = -1;
  double factor = 0;
  double weight = 0;
};

/// Every grid point's major lights and its tail.
struct Selection {
  std::vector<uint32_t> offset;  ///< point i's major lights are [offset[i], offset[i + 1])
  std::vector<uint32_t> light;   ///< major lights, ascending per point
  std::vector<double> factor;    ///< their unoccluded factors (LightModel::factor of the whole)
  /// Point i's minor lights solved one by one (stochastic_minor off) are
  /// [minor_offset[i], minor_offset[i + 1]) of minor and minor_factor, ascending.
  std::vector<uint32_t> minor_offset, minor;
  std::vector<double> minor_factor;
  /// Point i's clusters solved as their representative (stochastic_clusters off) are
  /// [rep_offset[i], rep_offset[i + 1]): the representative light (ascending), its factor at the
  /// point and the cluster's unoccluded irradiance there.
  std::vector<uint32_t> rep_offset, rep;
  std::vector<double> rep_factor;
  std::vector<Vec3> rep_unoccluded;
  std::vector<uint32_t> tail_offset;  ///< point i's tail is [tail_offset[i], tail_offset[i + 1])
  std::vector<TailCandidate> tail;
  std::vector<uint64_t> seed;  ///< each point's seed for its tail
};

/// Adds a cluster solved through its representative to `d`: the cluster's unoccluded light times
/// the representative's visible share `seen`.
inline void add_cluster(Vec3 unoccluded, double seen, DirectLight& d) {
  d.irradiance += unoccluded * float(seen);
  d.unoccluded += luminance(unoccluded);
  d.visible += float(luminance(unoccluded) * seen);
}

class LightSelector {
 public:
  LightSelector(const std::vector<std::unique_ptr<lights::LightModel>>& models,
                const LightSelectionParams& params);
  /// Whether the selection works: it is on and there is more than one light.
  bool active() const { return active_; }
  /// Selects the major lights and the tail of every valid grid point. `named`
  /// (kSelectionCounterCount entries) gets the counts.
  void select(const PointGrid& grid, uint64_t seed, uint64_t* named, Selection& out) const;

  /// Adds point i's tail estimate to `out`, tracing the picks' rays.
  void add_tail(const ShadingPoint& p, size_t i, const Selection& selection,
                const backend::RayQueries& rays, backend::QueryCounters& counters, uint64_t* named,
                DirectLight& out) const;

 private:
  void select_point(const ShadingPoint& p, const std::vector<uint32_t>& lights,
                    const std::vector<int>& clusters, const Vec3* cluster_light, uint64_t* named,
                    std::vector<TailCandidate>& scratch, Selection& out) const;
  Vec3 cluster_irradiance(int cluster, const ShadingPoint& p, uint64_t* named) const;
  void block_cluster_light(const PointGrid& grid, int bx, int by, const std::vector<int>& clusters,
                           uint64_t* named, std::vector<Vec3>& light) const;

  const std::vector<std::unique_ptr<lights::LightModel>>& models_;
  LightSelectionParams params_;
  bool active_ = false;
  std::unique_ptr<lights::LightTree> tree_;
};

}  // namespace penumbra::integrator
