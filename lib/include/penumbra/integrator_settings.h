#pragma once
// Integrator settings. A scene file's "integrator" block and the command line both fill an
// IntegratorSettings (every field optional); the renderer takes the command line's value, else
// the scene's, else the integrator's default. Values are checked when a render starts, against
// the chosen integrator's parameter table (penumbra/parameters.h), and errors name where a value
// was given.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <type_traits>

#include "penumbra/parameters.h"

namespace penumbra {

/// The integrator used when none is named.
inline constexpr const char* kDefaultIntegrator = "adaptive";

/// Quality as the one knob: what the render is to reach, instead of thresholds. The renderer
/// renders a pilot (a spread of tiles) and sets the integrator's quality parameter from it
/// (the adaptive one's split_tolerance, brute force's light_samples).
struct QualityGoal {
  enum class Kind {
    target_error,  ///< the penumbra's relative RMSE against a converged render (0.01 = 1%)
    budget         ///< the render's mean visibility tests per pixel (the pilot's apart)
  };
  Kind kind = Kind::target_error;
  double value = 0;
  std::string origin;  ///< where it was given ("--budget", "scene.json: /integrator/budget")
  static constexpr double kMinError = 0.0005, kMaxError = 0.5;
  static constexpr double kMinBudget = 0.1, kMaxBudget = 1e6;
  /// Its name as a key ("target_error", "budget").
  const char* key() const { return kind == Kind::budget ? "budget" : "target_error"; }
};

/// Settings a scene file or command line may carry; unset fields fall through.
struct IntegratorSettings {
  std::optional<std::string> type;      ///< the integrator's name (penumbra/parameters.h)
  std::string type_origin;              ///< where `type` was given, for errors
  std::optional<uint64_t> seed;         ///< default 0
  std::optional<int> reflection_depth;  ///< mirror bounces, default 1
  std::optional<QualityGoal> goal;      ///< none: the thresholds as given or by default
  /// The integrator's parameters by key; only the chosen integrator's are used.
  std::map<std::string, GivenParameter> parameters;

  /// Sets parameter `key` ("noise_threshold"); `file` and `element` say where it was given.
  void set(const std::string& key, ParameterValue value, const std::string& file = "",
           const std::string& element = "");
  /// Text and int values (which would otherwise convert to bool or be ambiguous).
  void set(const std::string& key, const char* text) { set(key, std::string(text)); }
  template <class Int,
            std::enable_if_t<std::is_integral_v<Int> && !std::is_same_v<Int, bool>, int> = 0>
  void set(const std::string& key, Int value) {
    set(key, ParameterValue(int64_t(value)));
  }
  /// This, with unset fields taken from `fallback`.
  IntegratorSettings over(const IntegratorSettings& fallback) const;
};

}  // namespace penumbra
