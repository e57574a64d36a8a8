#include "penumbra/integrator_settings.h"

#include <sstream>

namespace penumbra {

void IntegratorSettings::set(const std::string& key, ParameterValue value, const std::string& file,
                             const std::string& element) {
  parameters[key] = GivenParameter{std::move(value), file, element.empty() ? key : element};
}

IntegratorSettings IntegratorSettings::over(const IntegratorSettings& f) const {
  IntegratorSettings r = *this;
  if (!r.type) r.type = f.type, r.type_origin = f.type_origin;
  if (!r.seed) r.seed = f.seed;
  if (!r.reflection_depth) r.reflection_depth = f.reflection_depth;
  r.parameters.insert(f.parameters.begin(), f.parameters.end());  // keeps ours where both set
  return r;
}

std::string ParameterInfo::flag() const {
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
