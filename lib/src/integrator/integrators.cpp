// The registry of integrators: one line each. Adding an integrator is its own file and a line
// here (docs/DESIGN.md §6.2); a library's user, or a test, registers one with
// register_integrator.

#include <stdexcept>

#include "direct_light_estimator.h"
#include "parameter_table.h"
#include "penumbra/error.h"
#include "penumbra/render.h"
#include "penumbra/text.h"

namespace penumbra {
namespace integrator {

const Integrator& adaptive_integrator();  // adaptive.cpp
const Integrator& brute_integrator();     // monte_carlo.cpp
const Integrator& ratio_integrator();     // monte_carlo.cpp
const Integrator& exact_integrator();     // exact.cpp

namespace {

std::vector<const Integrator*>& registry() {
  static std::vector<const Integrator*> all = {&adaptive_integrator(), &brute_integrator(),
                                               &ratio_integrator(), &exact_integrator()};
  return all;
}

const Integrator& require(const std::string& name) {
  if (const Integrator* i = find_integrator(name)) return *i;
  throw InputError("unknown integrator '" + name + "' (choices: " + join(integrator_names()) + ")");
}

const ParameterInfo* row(const Integrator& integrator, const std::string& key) {
  for (const ParameterInfo& p : integrator.parameters)
    if (p.key == key) return &p;
  return nullptr;
}

}  // namespace

const Integrator* find_integrator(const std::string& name) {
  for (const Integrator* i : registry())
    if (i->name == name) return i;
  return nullptr;
}

void register_integrator(const Integrator& integrator) {
  if (find_integrator(integrator.name))
    throw std::logic_error("an integrator called '" + integrator.name + "' is registered already");
  registry().push_back(&integrator);
}

}  // namespace integrator

std::vector<std::string> integrator_names() {
  std::vector<std::string> names;
  for (const integrator::Integrator* i : integrator::registry()) names.push_back(i->name);
  return names;
}

const std::vector<ParameterInfo>& integrator_parameters(const std::string& name) {
  return integrator::require(name).parameters;
}

std::string integrator_summary(const std::string& name) {
  return integrator::require(name).summary;
}

std::string integrator_quality_parameter(const std::string& name) {
  return integrator::require(name).quality.parameter;
}

// Every given value is checked against its row. A parameter of another integrator has no effect
// (a warning); one no integrator has is an error naming where it was given.
std::vector<std::string> check_settings(const IntegratorSettings& settings) {
  using integrator::row;
  const std::string name = settings.type.value_or(kDefaultIntegrator);
  const integrator::Integrator* chosen = integrator::find_integrator(name);
  if (!chosen)
    throw InputError(
        "", settings.type_origin,
        "unknown integrator '" + name + "' (choices: " + join(integrator_names()) + ")");
  std::vector<std::string> warnings;
  for (const auto& [key, given] : settings.parameters) {
    if (!given.old_key.empty()) {
      const std::string where =
          given.file.empty() ? given.element : given.file + ": " + given.element;
      warnings.push_back(where + " is the old name of " +
                         (given.file.empty() ? "--" + parameter_flag(key) : key) +
                         " (light samples per light; in pbrt, Mitsuba and Cycles spp counts "
                         "camera samples per pixel: --pixel-samples)");
    }
    if (const ParameterInfo* own = row(*chosen, key)) {
      integrator::check_parameter(*own, given);
      continue;
    }
    std::vector<std::string> others;
    for (const integrator::Integrator* other : integrator::registry())
      if (const ParameterInfo* info = row(*other, key)) {
        integrator::check_parameter(*info, given);  // a bad value is bad for any integrator
        others.push_back(other->name);
      }
    if (others.empty()) {
      std::vector<std::string> keys;
      for (const ParameterInfo& p : chosen->parameters) keys.push_back(p.key);
      throw InputError(given.file, given.element,
                       "unknown integrator parameter '" + key + "' (" + name +
                           " takes: " + (keys.empty() ? std::string("none") : join(keys)) + ")");
    }
    const std::string where =
        given.file.empty() ? given.element : given.file + ": " + given.element;
    warnings.push_back(where + " has no effect with the " + name + " integrator (it is for " +
                       join(others) + ")");
  }
  return warnings;
}

}  // namespace penumbra
