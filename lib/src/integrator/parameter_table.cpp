// Converting given parameter values to a table row's kind, with errors that name where the
// value was given ("scene.json: /integrator/spp: value 0 out of range [1, 1048576]").

#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <sstream>

#include "parameter_table.h"
#include "penumbra/error.h"
#include "penumbra/text.h"

namespace penumbra::integrator {
namespace {

[[noreturn]] void fail(const GivenParameter& g, const std::string& what) {
  throw InputError(g.file, g.element, what);
}

std::string number_text(double v) {
  std::ostringstream s;
  s << std::setprecision(15) << v;
  return s.str();
}

// Text from the command line as a number: the whole text, nothing left over.
bool parse_number(const std::string& text, double& out) {
  if (text.empty()) return false;
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size();
}

void check_range(const ParameterInfo& info, const GivenParameter& g, double v,
                 const std::string& shown) {
  if (v < info.min || v > info.max)
    fail(g, "value " + shown + " out of range [" + number_text(info.min) + ", " +
                number_text(info.max) + "]");
}

}  // namespace

int64_t read_integer(const ParameterInfo& info, const GivenParameter& g) {
  int64_t v = 0;
  if (auto* i = std::get_if<int64_t>(&g.value)) {
    v = *i;
  } else if (auto* t = std::get_if<std::string>(&g.value)) {
    double d = 0;
    if (!parse_number(*t, d) || d != std::floor(d) || std::fabs(d) > 9e15)
      fail(g, "expected an integer, not '" + *t + "'");
    v = int64_t(d);
  } else {
    fail(g, "expected an integer");
  }
  check_range(info, g, double(v), std::to_string(v));
  return v;
}

double read_real(const ParameterInfo& info, const GivenParameter& g) {
  double v = 0;
  if (auto* d = std::get_if<double>(&g.value)) {
    v = *d;
  } else if (auto* i = std::get_if<int64_t>(&g.value)) {
    v = double(*i);
  } else if (auto* t = std::get_if<std::string>(&g.value)) {
    if (!parse_number(*t, v)) fail(g, "expected a number, not '" + *t + "'");
  } else {
    fail(g, "expected a number");
  }
  if (!std::isfinite(v)) fail(g, "expected a finite number");
  check_range(info, g, v, number_text(v));
  return v;
}

bool read_boolean(const ParameterInfo&, const GivenParameter& g) {
  if (auto* b = std::get_if<bool>(&g.value)) return *b;
  if (auto* t = std::get_if<std::string>(&g.value)) {
    if (*t == "on" || *t == "true") return true;
    if (*t == "off" || *t == "false") return false;
    fail(g, "expected on or off, not '" + *t + "'");
  }
  fail(g, "expected true or false");
}

std::string read_choice(const ParameterInfo& info, const GivenParameter& g) {
  std::string text;
  if (auto* t = std::get_if<std::string>(&g.value))
    text = *t;
  else if (auto* i = std::get_if<int64_t>(&g.value))
    text = std::to_string(*i);  // "blocks": 8
  else if (auto* b = std::get_if<bool>(&g.value))
    text = *b ? "on" : "off";  // a switch that became a choice: "shaft_culling": true
  else
    fail(g, "expected one of " + join(info.choices));
  for (const std::string& c : info.choices)
    if (c == text) return text;
  fail(g, "unknown value '" + text + "' (choices: " + join(info.choices) + ")");
}

void check_parameter(const ParameterInfo& info, const GivenParameter& given) {
  switch (info.kind) {
    case ParameterKind::integer:
      read_integer(info, given);
      return;
    case ParameterKind::real:
      read_real(info, given);
      return;
    case ParameterKind::boolean:
      read_boolean(info, given);
      return;
    case ParameterKind::choice:
      read_choice(info, given);
      return;
  }
}

}  // namespace penumbra::integrator
