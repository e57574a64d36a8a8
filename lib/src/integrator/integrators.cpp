// The registry of integrators: one line each. Adding an integrator is its own file, a line
// here and one in lib/CMakeLists.txt (docs/DESIGN.md, "How to add an integrator").

#include "direct_light_estimator.h"
#include "penumbra/error.h"
#include "penumbra/text.h"

namespace penumbra {
namespace integrator {

const Integrator& adaptive_integrator();  // adaptive.cpp
const Integrator& brute_integrator();     // monte_carlo.cpp
const Integrator& ratio_integrator();     // monte_carlo.cpp

namespace {

const std::vector<const Integrator*>& registry() {
  static const std::vector<const Integrator*> all = {&adaptive_integrator(), &brute_integrator(),
                                                     &ratio_integrator()};
  return all;
}

const Integrator& require(const std::string& name) {
  if (const Integrator* i = find_integrator(name)) return *i;
  throw InputError("unknown integrator '" + name + "' (choices: " + join(integrator_names()) + ")");
}

}  // namespace

const Integrator* find_integrator(const std::string& name) {
  for (const Integrator* i : registry())
    if (i->name == name) return i;
  return nullptr;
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

}  // namespace penumbra
