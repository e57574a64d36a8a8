// Parsing a scene file's JSON (json_document.h).

#include "json_document.h"

#include <set>
#include <vector>

#include "penumbra/cancel.h"
#include "penumbra/error.h"
#include "penumbra/stopwatch.h"

namespace penumbra::scene {
namespace {

// (Not the DOM parser's callback: it rescans the parent at every object's end, quadratic in a
// list of 100,000 lights.)
class DuplicateKeyCheck final : public nlohmann::json_sax<json> {
 public:
  explicit DuplicateKeyCheck(const std::string& file) : file_(file) {}

  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override { return open(false); }
  bool start_array(std::size_t) override { return open(true); }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }
  bool key(string_t& key) override {
    Frame& top = stack_.back();
    if (!top.keys.insert(key).second)
      throw InputError(file_, pointer() + "/" + key,
                       "duplicate key '" + key + "' (the object already has one)");
    top.child = key;
    return true;
  }
  // Syntax errors are the DOM parser's to report, with their line.
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;
  }

 private:
  struct Frame {
    bool array = false;
    size_t count = 0;
    std::set<std::string> keys;
    std::string child;  // the key or index of the value being read
  };
  bool value() {
    if (++values_ % 65536 == 0 && cancel_requested()) throw CancelledError();  // large scenes
    if (!stack_.empty() && stack_.back().array)
      stack_.back().child = std::to_string(stack_.back().count++);
    return true;
  }
  bool open(bool array) {
    value();
    stack_.push_back(Frame{array, 0, {}, {}});
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }
  std::string pointer() const {  // of the innermost open container
    std::string p;
    for (size_t i = 0; i + 1 < stack_.size(); ++i) p += "/" + stack_[i].child;
    return p;
  }
  const std::string& file_;
  std::vector<Frame> stack_;
  size_t values_ = 0;
};

std::string line_and_column(const std::string& text, size_t byte) {
  size_t line = 1, col = 1;
  for (size_t i = 0; i + 1 < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

}  // namespace

json parse_json_document(const std::string& text, const std::string& name, LoadTimes& times) {
  try {
    Stopwatch parse;
    json doc = json::parse(text);
    times.parse = parse.seconds();
    Stopwatch checks;
    DuplicateKeyCheck duplicates(name);
    json::sax_parse(text, &duplicates);
    times.checks = checks.seconds();
    return doc;
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    // nlohmann's text is "[json.exception.parse_error.101] parse error at line 3, column 5: ..."
    size_t colon = what.find(": ");
    throw InputError(
        name, line_and_column(text, e.byte),
        "malformed JSON: " + (colon == std::string::npos ? what : what.substr(colon + 2)));
  } catch (const json::exception& e) {
    // e.g. out_of_range 406: a number too large for a double
    std::string what = e.what();
    const size_t bracket = what.find("] ");
    throw InputError(
        name, "",
        "malformed JSON: " + (bracket == std::string::npos ? what : what.substr(bracket + 2)));
  }
}

}  // namespace penumbra::scene
