#include "light_selection.h"

#include <algorithm>

#include "ray_batch.h"
#include "sampler.h"

namespace penumbra::integrator {

const char* const kSelectionCounterNames[kSelectionCounterCount] = {
    "lights_evaluated", "major_lights", "tail_picks", "cluster_picks"};

namespace {
// The tail's own seed purpose, apart from the estimators' per-light streams.
constexpr uint32_t kTailPurpose = 0x7a110000u;
constexpr int kBlock = 4;
constexpr int kMaxPicks = 256;

// The tail's cumulative weights, reused from point to point on each thread.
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
  out.seed.assign(n, 0);
  out.light.clear();
  out.factor.clear();
  out.tail.clear();
  // The cut of each 4x4 block, over its points' bounds.
  const int bw = (grid.width + kBlock - 1) / kBlock, bh = (grid.height + kBlock - 1) / kBlock;
  std::vector<std::vector<uint32_t>> lights(size_t(bw) * size_t(bh));
  std::vector<std::vector<int>> clusters(lights.size());
  for (int by = 0; by < bh; ++by)
    for (int bx = 0; bx < bw; ++bx) {
      Bounds3 receivers;
      for (int y = by * kBlock; y < std::min(grid.height, (by + 1) * kBlock); ++y)
        for (int x = bx * kBlock; x < std::min(grid.width, (bx + 1) * kBlock); ++x)
          if (grid.points[y * grid.width + x].valid)
            receivers.extend(grid.points[y * grid.width + x].position);
      const size_t b = size_t(by) * size_t(bw) + size_t(bx);
      if (!receivers.empty()) tree_->cut(receivers, params_.cluster_share, lights[b], clusters[b]);
    }
  std::vector<TailCandidate> scratch;
  for (int y = 0; y < grid.height; ++y) {
    if (grid.cancelled()) return;
    for (int x = 0; x < grid.width; ++x) {
      const size_t i = size_t(y) * size_t(grid.width) + size_t(x);
      const ShadingPoint& p = grid.points[i];
      if (p.valid) {
        const size_t b = size_t(y / kBlock) * size_t(bw) + size_t(x / kBlock);
        out.seed[i] = pixel_seed(seed, uint32_t(grid.x0 + x), uint32_t(grid.y0 + y),
                                 kTailPurpose ^ grid.seed_stream());
        select_point(p, lights[b], clusters[b], named, scratch, out);
      }
      out.offset[i + 1] = uint32_t(out.light.size());
      out.minor_offset[i + 1] = uint32_t(out.minor.size());
      out.tail_offset[i + 1] = uint32_t(out.tail.size());
    }
  }
}

void LightSelector::select_point(const ShadingPoint& p, const std::vector<uint32_t>& lights,
                                 const std::vector<int>& clusters, uint64_t* named,
                                 std::vector<TailCandidate>& c, Selection& out) const {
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
  // The leading lights by share are major until the rest hold at most tail_share of the total.
  std::sort(c.begin(), c.end(), [](const TailCandidate& a, const TailCandidate& b) {
    return a.weight != b.weight ? a.weight > b.weight : a.light < b.light;
  });
  size_t majors = 0;
  double rest = total;
  while (majors < c.size() && rest > params_.tail_share * total) rest -= c[majors++].weight;
  // In ascending light order: the integrators sum lights in scene order.
  std::sort(c.begin(), c.begin() + long(majors),
            [](const TailCandidate& a, const TailCandidate& b) { return a.light < b.light; });
  for (size_t k = 0; k < majors; ++k) {
    out.light.push_back(c[k].light);
    out.factor.push_back(c[k].factor);
  }
  named[kMajorLights] += majors;
  if (params_.stochastic_minor) {
    out.tail.insert(out.tail.end(), c.begin() + long(majors), c.end());
  } else {
    std::sort(c.begin() + long(majors), c.end(),
              [](const TailCandidate& a, const TailCandidate& b) { return a.light < b.light; });
    for (size_t k = majors; k < c.size(); ++k) {
      out.minor.push_back(c[k].light);
      out.minor_factor.push_back(c[k].factor);
    }
  }
  for (int k : clusters) {
    const double b = tree_->bound_at(k, p.position, p.normal);
    if (b > 0) out.tail.push_back({0, k, 0, b});
  }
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
    batch.add(p.shadow_origin, ls.point, &masks[traced / 16], LaneMask(1u << (traced % 16)),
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
