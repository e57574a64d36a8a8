#pragma once
// What estimators build from the scene alone (the adaptive one's occluder tree), kept for every
// estimator made for one render: the quality pilot's trials and a budget's waves each make an
// estimator of other parameters over the same scene, and need not build it again.

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace penumbra::integrator {

class EstimatorCache {
 public:
  /// The structure kept under `key`, built by `build` (returning a std::unique_ptr<T>) the
  /// first time. Thread-safe; every T under one key must be the same type.
  template <class T, class Build>
  std::shared_ptr<const T> get(const std::string& key, Build&& build) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::shared_ptr<const void>& kept = kept_[key];
    if (!kept) kept = std::shared_ptr<const T>(build());
    return std::static_pointer_cast<const T>(kept);
  }

 private:
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const void>> kept_;
};

}  // namespace penumbra::integrator
