#include "light_tree.h"

#include <algorithm>
#include <cmath>

namespace penumbra::lights {
namespace {

constexpr int kRoot = 0;

// Squared distance between two boxes (0 when they overlap).
double distance2(const Bounds3& a, const Bounds3& b) {
  double d2 = 0;
  for (int i = 0; i < 3; ++i) {
    const double gap = std::max({0.0, double(a.lo[i]) - b.hi[i], double(b.lo[i]) - a.hi[i]});
    d2 += gap * gap;
  }
  return d2;
}

// A light's luminance power: what its bound at distance d is times d^2.
double power_of(const LightModel& m) {
  const ParamRect whole;
  const double size = m.is_area() ? m.patch_area(whole) : m.extent(whole, 0);
  return double(luminance(m.emission())) * size;
}

}  // namespace

LightTree::LightTree(const std::vector<std::unique_ptr<LightModel>>& models) {
  const size_t n = models.size();
  if (n == 0) return;
  std::vector<Bounds3> boxes(n);
  std::vector<double> power(n);
  for (size_t i = 0; i < n; ++i) {
    for (Vec3 p : models[i]->hull()) boxes[i].extend(p);
    power[i] = power_of(*models[i]);
  }
  std::vector<uint32_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = uint32_t(i);
  nodes_.reserve(2 * n - 1);
  nodes_.emplace_back();
  build(0, order, 0, n, boxes, power);
}

// Median split of the lights' centres along the widest axis of their spread: rows of lights in
// a ceiling become balanced subtrees of neighbours.
void LightTree::build(int node, std::vector<uint32_t>& order, size_t begin, size_t end,
                      const std::vector<Bounds3>& boxes, const std::vector<double>& power) {
  Bounds3 box, centres;
  double total = 0;
  for (size_t i = begin; i < end; ++i) {
    box.extend(boxes[order[i]]);
    centres.extend(boxes[order[i]].center());
    total += power[order[i]];
  }
  nodes_[size_t(node)].box = box;
  nodes_[size_t(node)].power = total;
  nodes_[size_t(node)].count = uint32_t(end - begin);
  // The representative: the light nearest the power-weighted centre of the node's lights, so
  // that its view of the scene is the node's on average.
  Vec3 centre;
  for (size_t i = begin; i < end; ++i)
    centre += boxes[order[i]].center() *
              float(total > 0 ? power[order[i]] / total : 1.0 / double(end - begin));
  uint32_t nearest = order[begin];
  float best = INFINITY;
  for (size_t i = begin; i < end; ++i) {
    const Vec3 d = boxes[order[i]].center() - centre;
    const float d2 = dot(d, d);
    if (d2 < best || (d2 == best && order[i] < nearest)) best = d2, nearest = order[i];
  }
  nodes_[size_t(node)].representative = nearest;
  if (end - begin == 1) {
    nodes_[size_t(node)].light = order[begin];
    return;
  }
  const Vec3 spread = centres.extent();
  const int axis =
      spread.x >= spread.y && spread.x >= spread.z ? 0 : (spread.y >= spread.z ? 1 : 2);
  const size_t mid = begin + (end - begin) / 2;
  std::nth_element(order.begin() + long(begin), order.begin() + long(mid),
                   order.begin() + long(end), [&](uint32_t a, uint32_t b) {
                     const float ca = boxes[a].center()[axis], cb = boxes[b].center()[axis];
                     return ca != cb ? ca < cb : a < b;
                   });
  const int first = int(nodes_.size());
  nodes_[size_t(node)].first_child = first;
  nodes_.emplace_back();
  nodes_.emplace_back();
  build(first, order, begin, mid, boxes, power);
  build(first + 1, order, mid, end, boxes, power);
}

double LightTree::bound(int node, const Bounds3& receivers) const {
  const double d2 = distance2(nodes_[size_t(node)].box, receivers);
  return d2 > 0 ? nodes_[size_t(node)].power / d2 : INFINITY;
}

double LightTree::bound_at(int node, Vec3 x, Vec3 n) const {
  const Node& nd = nodes_[size_t(node)];
  Bounds3 point;
  point.extend(x);
  const double d2 = distance2(nd.box, point);
  double above = -INFINITY;  // the largest n.(y - x) over the box's corners
  for (int c = 0; c < 8; ++c) {
    const Vec3 y{c & 1 ? nd.box.hi.x : nd.box.lo.x, c & 2 ? nd.box.hi.y : nd.box.lo.y,
                 c & 4 ? nd.box.hi.z : nd.box.lo.z};
    above = std::max(above, double(dot(n, y - x)));
  }
  if (!(above > 0)) return 0;
  if (!(d2 > 0)) return INFINITY;
  return nd.power * std::min(1.0, above / std::sqrt(d2)) / d2;
}

void LightTree::cut(const Bounds3& receivers, double share, std::vector<uint32_t>& lights,
                    std::vector<int>& clusters) const {
  lights.clear();
  clusters.clear();
  if (nodes_.empty()) return;
  struct Entry {
    double bound;
    int node;
    bool operator<(const Entry& o) const {
      return bound != o.bound ? bound < o.bound : node > o.node;
    }
  };
  // Inner nodes of the cut, a heap with the largest bound on top (reused on each thread).
  thread_local std::vector<Entry> open;
  open.clear();
  double total = 0;  // the bounds' sum over the cut (finite nodes)
  auto add = [&](int node) {
    const Node& n = nodes_[size_t(node)];
    const double b = bound(node, receivers);
    if (!std::isinf(b)) total += b;
    if (n.first_child < 0)
      lights.push_back(n.light);
    else
      open.push_back({b, node}), std::push_heap(open.begin(), open.end());
  };
  add(kRoot);
  // Open the largest node while it holds more than `share` of the total (an unbounded node
  // always opens: it touches the receivers).
  while (!open.empty()) {
    const Entry top = open.front();
    if (!std::isinf(top.bound) && top.bound <= share * total) break;
    std::pop_heap(open.begin(), open.end());
    open.pop_back();
    if (!std::isinf(top.bound)) total -= top.bound;
    const int c = nodes_[size_t(top.node)].first_child;
    add(c);
    add(c + 1);
  }
  for (const Entry& e : open) clusters.push_back(e.node);
  std::sort(lights.begin(), lights.end());
  std::sort(clusters.begin(), clusters.end());
}

void LightTree::lights_below(int node, std::vector<uint32_t>& out) const {
  const Node& n = nodes_[size_t(node)];
  if (n.first_child < 0) {
    out.push_back(n.light);
    return;
  }
  lights_below(n.first_child, out);
  lights_below(n.first_child + 1, out);
}

uint32_t LightTree::pick(int node, Vec3 x, Vec3 n, float u, double& probability) const {
  probability = 1;
  double r = u;
  for (;;) {
    const Node& nd = nodes_[size_t(node)];
    if (nd.first_child < 0) return nd.light;
    // A child whose box holds x takes its power at a distance of its own size: every light that
    // can light x keeps a chance (any positive weights keep the estimate unbiased).
    auto weight = [&](int c) {
      const double b = bound_at(c, x, n);
      if (std::isfinite(b)) return b;
      const Bounds3& box = nodes_[size_t(c)].box;
      return nodes_[size_t(c)].power / std::max(1e-12, double(dot(box.extent(), box.extent())));
    };
    const double a = weight(nd.first_child), b = weight(nd.first_child + 1);
    const double pa = a + b > 0 ? a / (a + b) : 0.5;
    if (r < pa) {
      probability *= pa;
      r = r / pa;
      node = nd.first_child;
    } else {
      probability *= 1 - pa;
      r = (r - pa) / (1 - pa);
      node = nd.first_child + 1;
    }
    r = std::min(r, 0.99999999);
  }
}

}  // namespace penumbra::lights
