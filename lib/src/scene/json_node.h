#pragma once
// A JSON value of a scene file with the file and the JSON pointer it came from, and typed,
// checked accessors whose errors name both: "scene.json: /lights/1/edge_v: expected an array of
// 3 numbers". Unknown keys are errors (expect_object), with the nearest allowed one suggested.

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <string>

#include "penumbra/error.h"
#include "penumbra/math.h"
#include "penumbra/text.h"

namespace penumbra::scene {

using nlohmann::json;

// A JSON value with the file and pointer it came from, and typed, checked accessors.
class JsonNode {
 public:
  JsonNode(const json& value, std::string file, std::string pointer)
      : value_(value), file_(std::move(file)), pointer_(std::move(pointer)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(file_, pointer_.empty() ? "/" : pointer_, what);
  }
  const json& raw() const { return value_; }
  const std::string& pointer() const { return pointer_; }
  const std::string& file() const { return file_; }

  bool has(const char* key) const { return value_.is_object() && value_.contains(key); }
  JsonNode operator[](const char* key) const {
    if (!has(key)) fail(std::string("missing required key '") + key + "'");
    return JsonNode(value_.at(key), file_, pointer_ + "/" + key);
  }
  JsonNode at(size_t i) const {
    return JsonNode(value_.at(i), file_, pointer_ + "/" + std::to_string(i));
  }
  size_t size() const { return value_.size(); }

  void expect_object(std::initializer_list<const char*> allowed) const {
    if (!value_.is_object()) fail("expected an object");
    for (auto it = value_.begin(); it != value_.end(); ++it) {
      bool ok = false;
      for (const char* k : allowed) ok = ok || it.key() == k;
      if (!ok) {
        const std::string near = nearest_name(it.key(), allowed);
        JsonNode(it.value(), file_, pointer_ + "/" + it.key())
            .fail("unknown key '" + it.key() + "'" +
                  (near.empty() ? std::string() : " (did you mean '" + near + "'?)") +
                  " (allowed: " + join(allowed) + ")");
      }
    }
  }
  void expect_array() const {
    if (!value_.is_array()) fail("expected an array");
  }
  double number() const {
    if (!value_.is_number()) fail("expected a number");
    double v = value_.get<double>();
    if (!std::isfinite(v)) fail("expected a finite number");
    return v;
  }
  double number_in(double lo, double hi) const {
    double v = number();
    if (v < lo || v > hi)
      fail("value " + value_.dump() + " out of range [" + fmt(lo) + ", " + fmt(hi) + "]");
    return v;
  }
  int64_t integer_in(int64_t lo, int64_t hi) const {
    if (!value_.is_number_integer()) fail("expected an integer");
    int64_t v = value_.get<int64_t>();
    if (v < lo || v > hi)
      fail("value " + std::to_string(v) + " out of range [" + std::to_string(lo) + ", " +
           std::to_string(hi) + "]");
    return v;
  }
  /// Any integer in [0, 2^64 - 1] (a seed).
  uint64_t unsigned_integer() const {
    if (value_.is_number_unsigned()) return value_.get<uint64_t>();
    if (!value_.is_number_integer()) fail("expected an integer");
    fail("value " + value_.dump() + " out of range [0, 18446744073709551615]");
  }
  bool boolean() const {
    if (!value_.is_boolean()) fail("expected true or false");
    return value_.get<bool>();
  }
  std::string string() const {
    if (!value_.is_string()) fail("expected a string");
    return value_.get<std::string>();
  }
  /// A number that fits in a float (the renderer's type): 1e39 is a finite double, not a float.
  float float_number() const {
    const double v = number();
    if (std::fabs(v) > double(std::numeric_limits<float>::max()))
      fail("value " + value_.dump() + " does not fit in a 32-bit float (at most 3.4e38)");
    return float(v);
  }
  Vec3 vec3() const {
    if (!value_.is_array() || value_.size() != 3) fail("expected an array of 3 numbers");
    return {at(0).float_number(), at(1).float_number(), at(2).float_number()};
  }
  /// A position: every coordinate within +-kMaxCoordinate, so that distances stay finite.
  Vec3 point() const {
    const Vec3 p = vec3();
    for (size_t i = 0; i < 3; ++i)
      if (!(std::fabs((&p.x)[i]) <= kMaxCoordinate))
        at(i).fail("coordinate " + at(i).raw().dump() +
                   " is beyond +-1e17, the range a scene may use");
    return p;
  }
  Vec3 nonnegative_rgb() const {
    Vec3 c = vec3();
    if (c.x < 0 || c.y < 0 || c.z < 0) fail("colour components must be >= 0");
    if (!is_valid_radiance(c))
      fail("colour components must be at most 1e30 (the largest radiance)");
    return c;
  }
  Vec3 reflectance() const {
    Vec3 c = nonnegative_rgb();
    if (c.x > 1 || c.y > 1 || c.z > 1) fail("reflectance components must be in [0, 1]");
    return c;
  }

 private:
  static std::string fmt(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }
  const json& value_;
  std::string file_;
  std::string pointer_;
};

}  // namespace penumbra::scene
