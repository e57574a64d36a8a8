// What is the same for every light type: dispatch over the Light variant to the operations each
// type's file defines, the scene-file registry they make up, and the equal-form-factor split.

#include "light_model.h"

#include <type_traits>
#include <variant>

#include "penumbra/irradiance.h"

namespace penumbra {

const char* light_type_name(const Light& light) {
  return std::visit([](const auto& l) { return lights::type_name(l); }, light);
}

bool light_is_visible(const Light& light) {
  return std::visit(
      [](const auto& l) {
        if constexpr (std::is_same_v<std::decay_t<decltype(l)>, LinearLight>)
          return false;
        else
          return l.visible;
      },
      light);
}

std::string light_defect(const Light& light) {
  return std::visit([](const auto& l) { return lights::defect(l); }, light);
}

std::vector<LightProperty> describe_light(const Light& light) {
  return std::visit([](const auto& l) { return lights::describe(l); }, light);
}

Vec3 unoccluded_irradiance(const Light& light, Vec3 x, Vec3 n) {
  return std::visit([&](const auto& l) { return lights::unoccluded_irradiance(l, x, n); }, light);
}

namespace lights {
namespace {

// Calls f(Type<L>{}) for every alternative L of the Light variant, in order, until it returns
// true.
template <class F, size_t... I>
bool for_each_light_type(F&& f, std::index_sequence<I...>) {
  return (f(Type<std::variant_alternative_t<I, Light>>{}) || ...);
}
template <class F>
bool for_each_light_type(F&& f) {
  return for_each_light_type(f, std::make_index_sequence<std::variant_size_v<Light>>{});
}

}  // namespace

std::unique_ptr<LightModel> make_light_model(const Light& light) {
  return std::visit([](const auto& l) { return make_model(l); }, light);
}

std::vector<std::string> scene_light_types() {
  std::vector<std::string> names;
  for_each_light_type([&](auto type) {
    for (const char* name : scene_type_names(type)) names.push_back(name);
    return false;
  });
  return names;
}

std::optional<Light> read_light(const std::string& scene_type, const LightFields& fields) {
  std::optional<Light> light;
  for_each_light_type([&](auto type) {
    if (auto l = read(type, scene_type, fields)) light = std::move(*l);
    return bool(light);
  });
  return light;
}

double LightModel::even_split(Vec3 x, Vec3 n, const ParamRect& patch, int axis) const {
  const double lo = axis == 0 ? patch.s0 : patch.t0, hi = axis == 0 ? patch.s1 : patch.t1;
  const double mid = 0.5 * (lo + hi);
  // Equal form factor: bisection on the split parameter (the factor is monotone in it).
  const double whole = factor(x, n, patch);
  if (!(whole > 0)) return mid;
  double a = lo, b = hi;
  for (int i = 0; i < 12; ++i) {
    const double m = 0.5 * (a + b);
    ParamRect left = patch;
    (axis == 0 ? left.s1 : left.t1) = m;
    if (factor(x, n, left) < 0.5 * whole)
      a = m;
    else
      b = m;
  }
  return 0.5 * (a + b);
}

}  // namespace lights
}  // namespace penumbra
