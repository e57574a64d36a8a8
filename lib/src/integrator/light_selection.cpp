#include "light_selection.h"

#include <algorithm>

#include "ray_batch.h"
#include "sampler.h"

namespace penumbra::integrator {

const char* const kSelectionCounterNames[kSelectionCounterCount] = {
    "lights_evaluated",     "major_lights", "minor_lights_coarse",
    "clusters_represented", "tail_picks",   "cluster_picks"};

namespace {
// The tail's own seed purpose, apart from the estimators' per-light streams.
constexpr uint32_t kTailPurpose = 0x7a110000u;
constexpr int kBlock = 4;
constexpr int kMaxPicks = 256;

// Scratch reused from point to point on each thread: the minor lights' quickselect order and
// flags, the tail's cumulative weights.
std::vector<uint32_t>& order_scratch() {
  thread_local std::vector<uint32_t> v;
  return v;
}
std::vector<uint8_t>& flag_scratch() {
  thread_local std::vector<uint8_t> v;
  return v;
}
std::vector<double>& cumulative_scratch() {
  thread_local std::vector<double> v;
  return v;
}
}  // namespace

LightSelector::LightSelector(const std::vector<std::unique_ptr<lights::LightModel>>& models,
                             const LightSelectionParams& params)
    : models_(models), params_(params) {
  active_ = params_.light_selection && models_.size() > 1;
  if (active_) tree_ = std::make_unique<lights::LightTree>(models_);
}

void LightSelector::select(const PointGrid& grid, uint64_t seed, uint64_t* named,
                           Selection& out) const {
  const size_t n = size_t(grid.width) * size_t(grid.height);
  out.offset.assign(n + 1, 0);
  out.minor_offset.assign(n + 1, 0);
  out.tail_offset.assign(n + 1, 0);
  out.minor.clear();
  out.minor_factor.clear();
  out.rep_offset.assign(n + 1, 0);
  out.rep.clear();
  out.rep_factor.clear();
  out.rep_unoccluded.clear();
  out.seed.assign(n, 0);
  out.light.clear();
  out.factor.clear();
  out.tail.clear();
  // The cut of each 4x4 block, over its points' bounds.
  const int bw = (grid.width + kBlock - 1) / kBlock, bh = (grid.height + kBlock - 1) / kBlock;
  // Per block: its cut's lights and clusters (the containers are reused on each thread).
  thread_local std::vector<std::vector<uint32_t>> lights;
  thread_local std::vector<std::vector<int>> clusters;
  thread_local std::vector<std::vector<Vec3>> cluster_light;
  lights.resize(std::max(lights.size(), size_t(bw) * size_t(bh)));
  clusters.resize(lights.size());
  cluster_light.resize(lights.size());
  for (size_t b = 0; b < size_t(bw) * size_t(bh); ++b)
    lights[b].clear(), clusters[b].clear(), cluster_light[b].clear();
  for (int by = 0; by < bh; ++by)
    for (int bx = 0; bx < bw; ++bx) {
      if (grid.cancelled()) return;  // with thousands of lights a block's cut takes a while
      Bounds3 receivers;
      for (int y = by * kBlock; y < std::min(grid.height, (by + 1) * kBlock); ++y)
        for (int x = bx * kBlock; x < std::min(grid.width, (bx + 1) * kBlock); ++x)
          if (grid.points[y * grid.width + x].valid)
            receivers.extend(grid.points[y * grid.width + x].position);
      const size_t b = size_t(by) * size_t(bw) + size_t(bx);
      if (!receivers.empty()) tree_->cut(receivers, params_.cluster_share, lights[b], clusters[b]);
    }
  // Representative clusters: each cluster's unoccluded light at every point of its block.
  if (!params_.stochastic_clusters)
    for (int by = 0; by < bh; ++by)
      for (int bx = 0; bx < bw; ++bx) {
        if (grid.cancelled()) return;
        const size_t b = size_t(by) * size_t(bw) + size_t(bx);
        if (clusters[b].empty()) continue;
        block_cluster_light(grid, bx, by, clusters[b], named, cluster_light[b]);
      }
  thread_local std::vector<TailCandidate> scratch;
  for (int y = 0; y < grid.height; ++y) {
    if (grid.cancelled()) return;
    for (int x = 0; x < grid.width; ++x) {
      const size_t i = size_t(y) * size_t(grid.width) + size_t(x);
      const ShadingPoint& p = grid.points[i];
      if (p.valid) {
        const size_t b = size_t(y / kBlock) * size_t(bw) + size_t(x / kBlock);
        out.seed[i] = pixel_seed(seed, uint32_t(grid.x0 + x), uint32_t(grid.y0 + y),
                                 kTailPurpose ^ grid.seed_stream());
        const Vec3* light = cluster_light[b].empty()
                                ? nullptr
                                : &cluster_light[b][size_t((y % kBlock) * kBlock + x % kBlock) *
                                                    clusters[b].size()];
        select_point(p, lights[b], clusters[b], light, named, scratch, out);
      }
      out.offset[i + 1] = uint32_t(out.light.size());
      out.minor_offset[i + 1] = uint32_t(out.minor.size());
      out.rep_offset[i + 1] = uint32_t(out.rep.size());
      out.tail_offset[i + 1] = uint32_t(out.tail.size());
    }
  }
}

// Each cluster's unoccluded light at every point of block (bx, by), from its exact sum at the
// block's corners where the block is one smooth surface (a far cluster's light changes slowly
// across 4 pixels), else at every point: light[point * clusters + k].
void LightSelector::block_cluster_light(const PointGrid& grid, int bx, int by,
                                        const std::vector<int>& clusters, uint64_t* named,
                                        std::vector<Vec3>& light) const {
  const int x0 = bx * kBlock, y0 = by * kBlock;
  const int w = std::min(kBlock, grid.width - x0), h = std::min(kBlock, grid.height - y0);
  const size_t K = clusters.size();
  light.assign(size_t(kBlock * kBlock) * K, Vec3{});
  auto at = [&](int x, int y) -> const ShadingPoint& {
    return grid.points[(y0 + y) * grid.width + x0 + x];
  };
  bool smooth = w == kBlock && h == kBlock;
  for (int y = 0; y < h && smooth; ++y)
    for (int x = 0; x < w && smooth; ++x)
      smooth = at(x, y).valid && at(x, y).mesh == at(0, 0).mesh &&
               dot(at(x, y).normal, at(0, 0).normal) >= 0.9f;
  for (size_t k = 0; k < K; ++k) {
    if (smooth) {
      const int e = kBlock - 1;
      const Vec3 c00 = cluster_irradiance(clusters[k], at(0, 0), named),
                 c10 = cluster_irradiance(clusters[k], at(e, 0), named),
                 c01 = cluster_irradiance(clusters[k], at(0, e), named),
                 c11 = cluster_irradiance(clusters[k], at(e, e), named);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const float u = float(x) / e, v = float(y) / e;
          light[size_t(y * kBlock + x) * K + k] =
              (c00 * (1 - u) + c10 * u) * (1 - v) + (c01 * (1 - u) + c11 * u) * v;
        }
    } else {
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          if (at(x, y).valid)
            light[size_t(y * kBlock + x) * K + k] =
                cluster_irradiance(clusters[k], at(x, y), named);
    }
  }
}

Vec3 LightSelector::cluster_irradiance(int cluster, const ShadingPoint& p, uint64_t* named) const {
  thread_local std::vector<uint32_t> below;
  below.clear();
  tree_->lights_below(cluster, below);
  Vec3 sum;
  for (uint32_t l : below) {
    const double f = models_[l]->factor(p.position, p.normal, lights::ParamRect{});
    if (f > 0) sum += models_[l]->irradiance_scale() * float(f);
  }
  named[kLightsEvaluated] += below.size();
  return sum;
}

void LightSelector::select_point(const ShadingPoint& p, const std::vector<uint32_t>& lights,
                                 const std::vector<int>& clusters, const Vec3* cluster_light,
                                 uint64_t* named, std::vector<TailCandidate>& c,
                                 Selection& out) const {
  c.clear();
  double total = 0;
  for (uint32_t l : lights) {
    const double f = models_[l]->factor(p.position, p.normal, lights::ParamRect{});
    ++named[kLightsEvaluated];
    if (!(f > 0)) continue;
    const double w = double(luminance(models_[l]->irradiance_scale())) * f;
    c.push_back({l, -1, f, w});
    total += w;
  }
  // The leading lights by share are major until the rest hold at most tail_share of the total:
  // the minor lights are the most of the smallest whose sum stays within it, found by a
  // weighted quickselect (expected linear; a sort per point cost a tenth of the render).
  // Candidates are in ascending light order, and so are the lists made from them.
  const size_t n = c.size();
  const double budget = params_.tail_share * total;
  std::vector<uint32_t>& order = order_scratch();
  order.resize(n);
  for (size_t k = 0; k < n; ++k) order[k] = uint32_t(k);
  auto smaller = [&](uint32_t a, uint32_t b) {  // unique keys: weight, then the higher light
    return c[a].weight != c[b].weight ? c[a].weight < c[b].weight : c[a].light > c[b].light;
  };
  size_t lo = 0, hi = n, minors = 0;
  double taken = 0;
  while (lo < hi) {
    std::swap(order[lo + (hi - lo) / 2], order[hi - 1]);
    const uint32_t pivot = order[hi - 1];
    const size_t split =
        size_t(std::partition(order.begin() + long(lo), order.begin() + long(hi - 1),
                              [&](uint32_t k) { return smaller(k, pivot); }) -
               order.begin());
    std::swap(order[split], order[hi - 1]);
    double below = 0;
    for (size_t k = lo; k < split; ++k) below += c[order[k]].weight;
    if (taken + below > budget) {
      hi = split;  // the cut is among the smaller ones
      continue;
    }
    taken += below;
    if (taken + c[pivot].weight > budget) {
      lo = hi = split;  // the pivot is the smallest major light
      break;
    }
    taken += c[pivot].weight;
    lo = split + 1;
  }
  minors = lo;
  std::vector<uint8_t>& minor = flag_scratch();
  minor.assign(n, 0);
  for (size_t k = 0; k < minors; ++k) minor[order[k]] = 1;
  const size_t majors = n - minors;
  for (size_t k = 0; k < n; ++k)
    if (!minor[k]) out.light.push_back(c[k].light), out.factor.push_back(c[k].factor);
  named[kMajorLights] += majors;
  if (params_.stochastic_minor) {
    for (size_t k = 0; k < n; ++k)
      if (minor[k]) out.tail.push_back(c[k]);
  } else {
    for (size_t k = 0; k < n; ++k)
      if (minor[k]) out.minor.push_back(c[k].light), out.minor_factor.push_back(c[k].factor);
    named[kMinorLights] += minors;
  }
  if (params_.stochastic_clusters) {
    for (int k : clusters) {
      const double b = tree_->bound_at(k, p.position, p.normal);
      if (b > 0) out.tail.push_back({0, k, 0, b});
    }
    return;
  }
  // Each cluster through its representative, in ascending order of the representatives.
  const size_t first = out.rep.size();
  for (size_t k = 0; k < clusters.size(); ++k) {
    if (!(luminance(cluster_light[k]) > 0)) continue;
    const uint32_t r = tree_->representative(clusters[k]);
    out.rep.push_back(r);
    out.rep_factor.push_back(models_[r]->factor(p.position, p.normal, lights::ParamRect{}));
    out.rep_unoccluded.push_back(cluster_light[k]);
    ++named[kLightsEvaluated];
    ++named[kClusters];
  }
  std::vector<size_t> rep_order(out.rep.size() - first);
  for (size_t k = 0; k < rep_order.size(); ++k) rep_order[k] = first + k;
  std::sort(rep_order.begin(), rep_order.end(),
            [&](size_t a, size_t b) { return out.rep[a] < out.rep[b]; });
  std::vector<uint32_t> rep;
  std::vector<double> factor;
  std::vector<Vec3> light;
  for (size_t k : rep_order)
    rep.push_back(out.rep[k]), factor.push_back(out.rep_factor[k]),
        light.push_back(out.rep_unoccluded[k]);
  std::copy(rep.begin(), rep.end(), out.rep.begin() + long(first));
  std::copy(factor.begin(), factor.end(), out.rep_factor.begin() + long(first));
  std::copy(light.begin(), light.end(), out.rep_unoccluded.begin() + long(first));
}

void LightSelector::add_tail(const ShadingPoint& p, size_t i, const Selection& selection,
                             const backend::RayQueries& rays, backend::QueryCounters& counters,
                             uint64_t* named, DirectLight& out) const {
  const TailCandidate* c = selection.tail.data() + selection.tail_offset[i];
  const size_t count = selection.tail_offset[i + 1] - selection.tail_offset[i];
  // The minor lights' unoccluded light, exactly.
  Vec3 exact;
  double unoccluded = 0, weights = 0;
  std::vector<double>& cumulative = cumulative_scratch();
  cumulative.resize(count + 1);
  cumulative[0] = 0;
  for (size_t k = 0; k < count; ++k) {
    weights += c[k].weight;
    cumulative[k + 1] = weights;
    if (c[k].cluster >= 0) continue;
    exact += models_[c[k].light]->irradiance_scale() * float(c[k].factor);
    unoccluded += c[k].weight;
  }
  if (!(weights > 0)) return;
  // Picks in proportion to the square of the tail's share of the point's light: the tail's noise
  // is its share times the noise of its visible fraction, so this keeps the noise relative to the
  // point's light about even; tail_samples where the share is tail_share or more.
  int M = std::min(params_.tail_samples, kMaxPicks);
  const double share = weights / (double(out.unoccluded) + weights);
  if (params_.tail_share > 0 && share < params_.tail_share)
    M = std::clamp(int(std::ceil(M * (share / params_.tail_share) * (share / params_.tail_share))),
                   1, M);
  const uint64_t seed = selection.seed[i];
  Vec3 shadows[kMaxPicks];  // what each traced pick subtracts when its ray is blocked; set below
  int traced = 0;
  Vec3 added;
  double added_unoccluded = 0;
  LaneMask masks[kMaxPicks / 16] = {};
  RayBatch batch(rays, counters);
  for (int m = 0; m < M; ++m) {
    // Stratified over the candidates' cumulative weights; the light point from other dimensions.
    const double u = sobol1(uint32_t(m), seed) * weights;
    const size_t k = std::min(
        count - 1,
        size_t(std::upper_bound(cumulative.begin() + 1, cumulative.end(), u) - cumulative.begin()) -
            1);
    const double cum = cumulative[k];
    const TailCandidate& pick = c[k];
    double chance = pick.weight / weights;
    uint32_t l = pick.light;
    if (pick.cluster >= 0) {
      double q = 1;
      const float r = float(std::clamp((u - cum) / pick.weight, 0.0, 0.99999994));
      l = tree_->pick(pick.cluster, p.position, p.normal, r, q);
      chance *= q;
      const double factor = models_[l]->factor(p.position, p.normal, lights::ParamRect{});
      ++named[kLightsEvaluated];
      ++named[kClusterPicks];
      if (!(factor > 0)) continue;
      const double scale = 1.0 / (chance * M);
      added += models_[l]->irradiance_scale() * float(factor * scale);
      added_unoccluded += double(luminance(models_[l]->irradiance_scale())) * factor * scale;
    } else {
      ++named[kTailPicks];
    }
    const Sample2 s = sobol2(uint32_t(m), mix64(seed ^ 0x3c6ef372fe94f82bull));
    const lights::LightSample ls = models_[l]->sample(p.position, p.normal, s.u, s.v);
    if (!(ls.geometry > 0)) continue;
    shadows[traced] = models_[l]->emission() * float(ls.geometry / (chance * M));
    batch.add_from_surface(p.shadow_origin, p.horizon_point, p.horizon_normal, ls.point,
                           &masks[traced / 16], LaneMask(1u << (traced % 16)),
                           &out.visibility_tests);
    ++traced;
  }
  batch.flush();
  Vec3 shadow;
  for (int t = 0; t < traced; ++t)
    if (!(masks[t / 16] & (1u << (t % 16)))) shadow += shadows[t];
  out.irradiance += exact + added - shadow;
  out.unoccluded += float(unoccluded + added_unoccluded);
  out.visible += float(unoccluded + added_unoccluded - double(luminance(shadow)));
}

}  // namespace penumbra::integrator
