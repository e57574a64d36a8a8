#pragma once
// Reading numbers out of ascii mesh files quickly: std::from_chars where it reads the number
// (several times faster than the C functions), else strtod / strtoll, which also take what
// from_chars does not ("+1", hexadecimal floats).

#include <charconv>
#include <cstdlib>

namespace penumbra::geometry {

/// `c_parse` (strtod or strtoll) on [p, end), NUL-terminated at end, by from_chars where it
/// reads the number: the end of the number, or p.
template <typename T, typename CParse>
const char* parse_number(const char* p, const char* end, T& x, CParse c_parse) {
  const char* q = p;
  while (q < end && (*q == ' ' || *q == '\t')) ++q;
  const auto [ptr, ec] = std::from_chars(q, end, x);
  if (ec == std::errc() && ptr != q) return ptr;
  char* c_end = nullptr;
  x = c_parse(p, &c_end);
  return c_end;
}

inline const char* parse_double(const char* p, const char* end, double& x) {
  return parse_number(p, end, x, [](const char* s, char** e) { return std::strtod(s, e); });
}

inline const char* parse_integer(const char* p, const char* end, long long& x) {
  return parse_number(p, end, x, [](const char* s, char** e) { return std::strtoll(s, e, 10); });
}

}  // namespace penumbra::geometry
