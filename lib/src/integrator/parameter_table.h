#pragma once
// An integrator's parameters as one table: each row binds a key to a member of the integrator's
// typed parameter struct, with its kind, range and help. The struct's member initialisers are
// the defaults. From the table come the ParameterInfo list (command line, --help), the checked
// reading of given values (scene files, command line) and the values a render used (--stats).
//
//   struct MyParams { int depth = 4; };
//   const ParameterTable<MyParams> table = ParameterTable<MyParams>()
//       .integer("depth", &MyParams::depth, 0, 16, "bisections per patch");

#include <functional>
#include <map>
#include <set>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "penumbra/integrator_settings.h"
#include "penumbra/parameters.h"

namespace penumbra::integrator {

/// A given value converted to a row's kind; throws InputError naming where it was given.
int64_t read_integer(const ParameterInfo& info, const GivenParameter& given);
double read_real(const ParameterInfo& info, const GivenParameter& given);
bool read_boolean(const ParameterInfo& info, const GivenParameter& given);
std::string read_choice(const ParameterInfo& info, const GivenParameter& given);
/// Checks a given value against its row, by the row's kind.
void check_parameter(const ParameterInfo& info, const GivenParameter& given);

template <class Params>
class ParameterTable {
 public:
  ParameterTable& integer(const char* key, int Params::*member, int min, int max,
                          const char* help) {
    ParameterInfo info{key, ParameterKind::integer, double(min), double(max), {}, {}, help};
    return add(
        info,
        [member](Params& p, const ParameterInfo& i, const GivenParameter& g) {
          p.*member = int(read_integer(i, g));
        },
        [member](const Params& p) { return ParameterValue(int64_t(p.*member)); });
  }
  ParameterTable& real(const char* key, double Params::*member, double min, double max,
                       const char* help) {
    ParameterInfo info{key, ParameterKind::real, min, max, {}, {}, help};
    return add(
        info,
        [member](Params& p, const ParameterInfo& i, const GivenParameter& g) {
          p.*member = read_real(i, g);
        },
        [member](const Params& p) { return ParameterValue(p.*member); });
  }
  ParameterTable& boolean(const char* key, bool Params::*member, const char* help) {
    ParameterInfo info{key, ParameterKind::boolean, 0, 1, {}, {}, help};
    return add(
        info,
        [member](Params& p, const ParameterInfo& i, const GivenParameter& g) {
          p.*member = read_boolean(i, g);
        },
        [member](const Params& p) { return ParameterValue(p.*member); });
  }
  /// A value named by text. Integer members report their value as a number in statistics.
  template <class T>
  ParameterTable& choice(const char* key, T Params::*member,
                         std::vector<std::pair<std::string, T>> names, const char* help) {
    ParameterInfo info{key, ParameterKind::choice, 0, 0, {}, {}, help};
    for (const auto& n : names) info.choices.push_back(n.first);
    add(
        info,
        [member, names](Params& p, const ParameterInfo& i, const GivenParameter& g) {
          const std::string text = read_choice(i, g);
          for (const auto& n : names)
            if (n.first == text) p.*member = n.second;
        },
        [member, names](const Params& p) {
          if constexpr (std::is_integral_v<T>) {
            return ParameterValue(int64_t(p.*member));
          } else {
            for (const auto& n : names)
              if (n.second == p.*member) return ParameterValue(n.first);
            return ParameterValue(std::string());
          }
        });
    for (const auto& n : names)  // the default by its name, also for integer members
      if (n.second == Params{}.*member) info_.back().default_text = n.first;
    return *this;
  }
  /// A default that depends on other parameters, applied after the given values with the set
  /// of keys that were given.
  ParameterTable& derive(std::function<void(Params&, const std::set<std::string>&)> rule) {
    derive_ = std::move(rule);
    return *this;
  }

  const std::vector<ParameterInfo>& info() const { return info_; }

  /// The parameters `given` sets (keys of other tables are left alone), checked.
  Params read(const std::map<std::string, GivenParameter>& given) const {
    Params p;
    std::set<std::string> keys;
    for (size_t r = 0; r < info_.size(); ++r) {
      auto it = given.find(info_[r].key);
      if (it == given.end()) continue;
      set_[r](p, info_[r], it->second);
      keys.insert(info_[r].key);
    }
    if (derive_) derive_(p, keys);
    return p;
  }

  /// What `p` holds, row by row.
  std::vector<ParameterSetting> values(const Params& p) const {
    std::vector<ParameterSetting> out;
    for (size_t r = 0; r < info_.size(); ++r) out.emplace_back(info_[r].key, get_[r](p));
    return out;
  }

  /// The row added last changes only how the sky is estimated (ParameterInfo::needs_sky).
  ParameterTable& needing_sky() {
    info_.back().needs_sky = true;
    return *this;
  }

 private:
  using Setter = std::function<void(Params&, const ParameterInfo&, const GivenParameter&)>;
  using Getter = std::function<ParameterValue(const Params&)>;
  ParameterTable& add(ParameterInfo info, Setter set, Getter get) {
    info.default_text = parameter_text(get(Params{}));
    info_.push_back(std::move(info));
    set_.push_back(std::move(set));
    get_.push_back(std::move(get));
    return *this;
  }
  std::vector<ParameterInfo> info_;
  std::vector<Setter> set_;
  std::vector<Getter> get_;
  std::function<void(Params&, const std::set<std::string>&)> derive_;
};

}  // namespace penumbra::integrator
