#pragma once
// A bounding-volume hierarchy of lights (as in Lightcuts, Walter et al. 2005, and pbrt-v4's BVH
// light sampler): every node holds the box of its lights' hulls and their power, so that how much
// a whole subtree can give a region of receivers is bounded without looking at its lights.
//
// The bound. A light of radiance L and area A lights a point at least d away from every point of
// it with irradiance at most L A / d^2 (both cosines are at most 1, the distance at least d); a
// line of intensity I per unit length and length l gives at most I l / d^2. So a node's lights,
// of luminance power P = sum L A + sum I l, give any point at distance >= d from its box at most
// P / d^2 (luminance of irradiance). At one point x with normal n, the cosine at x is at most
// c = max over the box's corners y of n.(y - x) / d (the numerator is linear in y, so its largest
// value over the box is at a corner), and the bound is P min(1, c) / d^2, zero when the whole box
// is below x's horizon. It ignores the lights' own orientation, so it is loose for lights that
// face away; it is never low.
//
// Lights describe themselves only; the tree does not trace rays (the integrator does).

#include <cstdint>
#include <memory>
#include <vector>

#include "light_model.h"

namespace penumbra::lights {

class LightTree {
 public:
  /// Builds the tree over `models` (indices into it are the lights' numbers).
  explicit LightTree(const std::vector<std::unique_ptr<LightModel>>& models);

  /// The bound of node `node` (see the file comment) over the box of receivers: the
  /// largest luminance of irradiance its lights can give any point in it. Infinite when the box
  /// touches the node's.
  double bound(int node, const Bounds3& receivers) const;

  /// The cut of the tree for the receivers in a box: `lights` gets the lights to evaluate one
  /// by one, `clusters` the nodes whose bound is at most `share` of the bounds' total over the
  /// cut (the cut is refined, largest bound first, until no node above that share is left).
  /// `share` = 0 lists every light.
  void cut(const Bounds3& receivers, double share, std::vector<uint32_t>& lights,
           std::vector<int>& clusters) const;

  /// A light of cluster `node`, chosen for the receiver at x (normal n) by descending to a child
  /// in proportion to its bound at x, from the uniform number u in [0, 1); `probability` gets
  /// the chance of the light chosen. Every light of the node that can light x has a chance above
  /// zero.
  uint32_t pick(int node, Vec3 x, Vec3 n, float u, double& probability) const;

  /// The bound of node `node` at the point x with normal n (the weight pick() descends by).
  double bound_at(int node, Vec3 x, Vec3 n) const;
  /// The light of node `node` nearest its lights' power-weighted centre: what stands for the
  /// node's lights where they are solved as one.
  uint32_t representative(int node) const { return nodes_[size_t(node)].representative; }
  /// The lights below node `node`, appended to `out`.
  void lights_below(int node, std::vector<uint32_t>& out) const;
  /// How many lights the node holds.
  uint32_t light_count(int node) const { return nodes_[size_t(node)].count; }

 private:
  struct Node {
    Bounds3 box;                  // the box of the lights' hulls
    double power = 0;             // luminance power: sum of L A (areas) and I l (lines)
    int first_child = -1;         // children are first_child and first_child + 1; -1 for a leaf
    uint32_t light = 0;           // a leaf's light
    uint32_t representative = 0;  // the light below nearest their power-weighted centre
    uint32_t count = 0;           // lights below
  };
  void build(int node, std::vector<uint32_t>& order, size_t begin, size_t end,
             const std::vector<Bounds3>& boxes, const std::vector<double>& power);

  std::vector<Node> nodes_;
};

}  // namespace penumbra::lights
