#pragma once
// Integrator parameters by name. Every integrator describes its parameters in one table (key,
// kind, range, default, help); the command line, scene files, validation, --help and the render
// statistics are all made from it, so a parameter is declared once.
//
//   penumbra::RenderParams params;
//   params.settings.type = "adaptive";
//   params.settings.set("noise_threshold", 0.25);     // checked when the render starts
//   for (const penumbra::ParameterInfo& p : penumbra::integrator_parameters("adaptive"))
//     std::printf("--%s  %s (default %s)\n", p.flag().c_str(), p.help.c_str(),
//     p.default_text.c_str());

#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace penumbra {

/// A parameter's value as a scene file or command line gives it. Text is converted to the
/// parameter's kind when it is checked ("0.5" for a real, "on" for a boolean, "8" for a choice).
using ParameterValue = std::variant<bool, int64_t, double, std::string>;

/// What kind of value a parameter takes.
enum class ParameterKind {
  integer,  ///< a whole number in [min, max]
  real,     ///< a finite number in [min, max]
  boolean,  ///< true/false (on/off on the command line)
  choice    ///< one of `choices`
};

/// One parameter of an integrator.
struct ParameterInfo {
  std::string key;  ///< as scene files spell it: "noise_threshold"
  ParameterKind kind = ParameterKind::integer;
  double min = 0, max = 0;           ///< integer and real
  std::vector<std::string> choices;  ///< choice
  std::string default_text;          ///< the default, as text
  std::string help;
  /// It changes only how the sky is estimated: without a sky it has no effect (the command
  /// line says so).
  bool needs_sky = false;
  /// The command-line flag: the key with dashes ("noise-threshold").
  std::string flag() const;
};

/// The command-line flag of parameter `key`: the key with dashes ("noise-threshold").
std::string parameter_flag(const std::string& key);

/// A value given for a parameter, with where it was given (for the error that names it).
struct GivenParameter {
  ParameterValue value;
  std::string file;     ///< the scene file, or empty for the command line
  std::string element;  ///< the JSON pointer, or the flag ("--light-samples")
  /// The old name the value was given under ("spp"), when it was: the render warns.
  std::string old_key;
};

/// Parameter keys that were renamed, old to new: still read, with a warning.
/// "spp" is "light_samples" since pbrt, Mitsuba and Cycles count camera samples per pixel by it.
const std::vector<std::pair<std::string, std::string>>& renamed_parameters();

/// A parameter and the value a render used, for statistics.
using ParameterSetting = std::pair<std::string, ParameterValue>;

/// The integrators Penumbra has, by name ("adaptive", "brute", "ratio"), the default first.
std::vector<std::string> integrator_names();

/// The parameters of the integrator `name`; throws InputError naming the choices when there is
/// no such integrator.
const std::vector<ParameterInfo>& integrator_parameters(const std::string& name);

/// A one-line description of the integrator `name`, for --help.
std::string integrator_summary(const std::string& name);

/// The parameter a quality goal (--target-error, --budget) turns for the integrator `name`
/// ("split_tolerance", "light_samples"), or empty when it takes no goal.
std::string integrator_quality_parameter(const std::string& name);

/// `value` as text ("0.5", "on", "corner"), as --help and messages print it.
std::string parameter_text(const ParameterValue& value);

}  // namespace penumbra
