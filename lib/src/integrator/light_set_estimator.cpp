// The light-set protocol (light_set_estimator.h).

#include "light_set_estimator.h"

#include <algorithm>

namespace penumbra::integrator {
namespace {

// Lights solved together: an estimator's workspace may hold a result per point and light of a
// chunk, which with thousands of lights would take gigabytes a tile. Each light's result does
// not depend on the others', and the sums run in light order: chunks change nothing.
constexpr size_t kLightChunk = 64;

class LightSetEstimator final : public DirectLightEstimator {
 public:
  LightSetEstimator(const EstimatorContext& context, const LightSelectionParams& selection,
                    const MakeLightEstimator& make)
      : rays_(context.rays), sky_(context.sky) {
    for (const Light& l : context.scene.lights) models_.push_back(lights::make_light_model(l));
    selector_ = std::make_unique<LightSelector>(models_, selection);
    estimator_ = make(models_);
    own_counters_ = estimator_->counter_names().size();
  }

  void estimate(const PointGrid& grid, uint64_t seed, EstimatorCounters& counters,
                DirectLight* out) const override {
    const size_t points = size_t(grid.width) * size_t(grid.height);
    for (size_t i = 0; i < points; ++i) out[i] = DirectLight{};
    thread_local Selection selection;  // reused: its lists keep their capacity
    uint64_t* selection_counters = &counters.named[own_counters_];
    const bool select = selector_->active();
    if (select) selector_->select(grid, seed, selection_counters, selection);
    thread_local Chunk chunk;
    const size_t L = models_.size();
    for (size_t first = 0; first < L; first += kLightChunk) {
      if (grid.cancelled()) return;
      const size_t end = std::min(L, first + kLightChunk);
      chunk.fill(grid, first, end, select ? &selection : nullptr);
      const LightJob job{grid,
                         seed,
                         counters,
                         first,
                         end,
                         chunk.offset.data(),
                         chunk.tasks.data(),
                         chunk.estimates.data(),
                         chunk.tests.data()};
      estimator_->solve(job);
      if (grid.cancelled()) return;
      for (size_t i = 0; i < points; ++i) {
        DirectLight& d = out[i];
        for (uint32_t k = chunk.offset[i]; k < chunk.offset[i + 1]; ++k) {
          const LightEstimate& e = chunk.estimates[k];
          if (chunk.cluster[k] >= 0) {
            add_cluster(selection.rep_unoccluded[size_t(chunk.cluster[k])], e.seen, d);
            continue;
          }
          d.irradiance += e.irradiance;
          d.specular += e.specular;
          d.unoccluded += e.unoccluded;
          d.visible += e.visible;
          d.noise = std::max(d.noise, e.noise);
        }
        d.visibility_tests += chunk.tests[i];
      }
    }
    if (select)
      for (size_t i = 0; i < points; ++i)
        if (grid.points[i].valid)
          selector_->add_tail(grid.points[i], i, selection, rays_, counters.queries,
                              selection_counters, out[i]);
    if (sky_)
      for (int i = 0; i < int(points); ++i) {
        if (grid.cancelled()) return;
        if (grid.points[i].valid) estimator_->solve_sky(grid, i, seed, *sky_, counters, out[i]);
      }
  }

  // The selection cuts the light tree per 4x4 block: tiles hold whole blocks.
  int tile_alignment() const override {
    return std::max(estimator_->tile_alignment(), selector_->active() ? 4 : 1);
  }
  std::vector<std::string> counter_names() const override {
    std::vector<std::string> names = estimator_->counter_names();
    names.insert(names.end(), std::begin(kSelectionCounterNames), std::end(kSelectionCounterNames));
    return names;
  }
  std::vector<ParameterSetting> parameters() const override { return estimator_->parameters(); }

 private:
  // One chunk's tasks, in the order the results are summed.
  struct Chunk {
    std::vector<uint32_t> offset;
    std::vector<LightTask> tasks;
    std::vector<int32_t> cluster;  // per task: its index in Selection::rep, or -1
    std::vector<LightEstimate> estimates;
    std::vector<uint32_t> tests;

    void fill(const PointGrid& grid, size_t first, size_t end, const Selection* selection) {
      const size_t points = size_t(grid.width) * size_t(grid.height);
      offset.assign(1, 0);
      tasks.clear();
      cluster.clear();
      for (size_t i = 0; i < points; ++i) {
        if (grid.points[i].valid) {
          if (selection)
            add_selected(*selection, i, first, end);
          else
            for (size_t l = first; l < end; ++l) add(LightTask{uint32_t(l)}, -1);
        }
        offset.push_back(uint32_t(tasks.size()));
      }
      estimates.assign(tasks.size(), LightEstimate{});
      tests.assign(points, 0);
    }

   private:
    void add(const LightTask& task, int32_t rep) {
      tasks.push_back(task);
      cluster.push_back(rep);
    }
    // Point i's major lights, minor lights and representatives in [first, end), merged into one
    // ascending list (each of the three is ascending, and a light is in one at most).
    void add_selected(const Selection& s, size_t i, size_t first, size_t end) {
      uint32_t a = s.offset[i], b = s.minor_offset[i], c = s.rep_offset[i];
      const uint32_t a1 = s.offset[i + 1], b1 = s.minor_offset[i + 1], c1 = s.rep_offset[i + 1];
      auto in_chunk = [&](uint32_t l) { return l >= first && l < end; };
      while (a < a1 || b < b1 || c < c1) {
        const uint32_t la = a < a1 ? s.light[a] : UINT32_MAX;
        const uint32_t lb = b < b1 ? s.minor[b] : UINT32_MAX;
        const uint32_t lc = c < c1 ? s.rep[c] : UINT32_MAX;
        if (la <= lb && la <= lc) {
          if (in_chunk(la)) add(LightTask{la, false, false, true, s.factor[a]}, -1);
          ++a;
        } else if (lb <= lc) {
          if (in_chunk(lb)) add(LightTask{lb, true, false, true, s.minor_factor[b]}, -1);
          ++b;
        } else {
          if (in_chunk(lc)) add(LightTask{lc, true, true, true, s.rep_factor[c]}, int32_t(c));
          ++c;
        }
      }
    }
  };

  const backend::RayQueries& rays_;
  const lights::Environment* sky_;
  LightModels models_;
  std::unique_ptr<LightSelector> selector_;
  std::unique_ptr<LightEstimator> estimator_;
  size_t own_counters_ = 0;
};

}  // namespace

std::unique_ptr<DirectLightEstimator> make_light_set_estimator(
    const EstimatorContext& context, const LightSelectionParams& selection,
    const MakeLightEstimator& make) {
  return std::make_unique<LightSetEstimator>(context, selection, make);
}

}  // namespace penumbra::integrator
