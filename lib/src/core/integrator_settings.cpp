#include "penumbra/integrator_settings.h"

#include <sstream>

namespace penumbra {

const std::vector<std::pair<std::string, std::string>>& renamed_parameters() {
  static const std::vector<std::pair<std::string, std::string>> renamed = {
      {"spp", "light_samples"}};
  return renamed;
}

void IntegratorSettings::set(const std::string& key, ParameterValue value, const std::string& file,
                             const std::string& element) {
  GivenParameter given{std::move(value), file, element.empty() ? key : element, ""};
  for (const auto& [old_key, new_key] : renamed_parameters())
    if (key == old_key) {
      given.old_key = old_key;
      parameters[new_key] = std::move(given);
      return;
    }
  parameters[key] = std::move(given);
}

IntegratorSettings IntegratorSettings::over(const IntegratorSettings& f) const {
  IntegratorSettings r = *this;
  if (!r.type) r.type = f.type, r.type_origin = f.type_origin;
  if (!r.seed) r.seed = f.seed;
  if (!r.reflection_depth) r.reflection_depth = f.reflection_depth;
  if (!r.goal) r.goal = f.goal;
  r.parameters.insert(f.parameters.begin(), f.parameters.end());  // keeps ours where both set
  return r;
}

std::string ParameterInfo::flag() const {
  return parameter_flag(key);
}

std::string parameter_flag(const std::string& key) {
  std::string f = key;
  for (char& c : f)
    if (c == '_') c = '-';
  return f;
}

std::string parameter_text(const ParameterValue& value) {
  if (auto* b = std::get_if<bool>(&value)) return *b ? "on" : "off";
  if (auto* i = std::get_if<int64_t>(&value)) return std::to_string(*i);
  if (auto* d = std::get_if<double>(&value)) {
    std::ostringstream s;
    s << *d;
    return s.str();
  }
  return std::get<std::string>(value);
}

}  // namespace penumbra
