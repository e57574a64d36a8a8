// Fuzz target: the output pattern expander (penumbra/output_pattern.h) with patterns, input
// names and frame numbers the input chooses: stems full of `{`, `}`, `#`, `/` and dots. What must
// hold: it ends (it never rescans what it put in), its result is the pattern with each `{stem}`
// replaced by the stem and the pattern's own last run of `#` by the frame; a stem it accepts never
// holds a `/` and is never "." or "..", so a substituted stem cannot leave the pattern's
// directory.
//
// The input: line 1 the pattern, line 2 the input's path, line 3 the frame (or empty: none).

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>

#include "penumbra/error.h"
#include "penumbra/output_pattern.h"

namespace {

// The expected result, by a second, plainer reading of the rule: the pattern split into
// literal characters, `{stem}` tokens and the one frame run.
std::string oracle(const std::string& pattern, const std::string& stem,
                   std::optional<int64_t> frame) {
  size_t run_end = frame ? pattern.rfind('#') : std::string::npos, run_begin = run_end;
  if (run_end != std::string::npos)
    while (run_begin > 0 && pattern[run_begin - 1] == '#') --run_begin;
  std::string out;
  for (size_t i = 0; i < pattern.size();) {
    if (run_end != std::string::npos && i == run_begin) {
      std::string digits = std::to_string(*frame < 0 ? -*frame : *frame);
      while (digits.size() < run_end - run_begin + 1) digits = "0" + digits;
      out += (*frame < 0 ? "-" : "") + digits;
      i = run_end + 1;
    } else if (pattern.substr(i, 6) == "{stem}") {
      out += stem;
      i += 6;
    } else {
      out += pattern[i++];
    }
  }
  return out;
}

size_t parent_steps(const std::string& path) {
  size_t n = 0;
  for (const auto& part : std::filesystem::path(path))
    if (part == "..") ++n;
  return n;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream lines(
      std::string(reinterpret_cast<const char*>(data), std::min<size_t>(size, 4096)));
  std::string pattern, input, frame_text;
  std::getline(lines, pattern);
  std::getline(lines, input);
  std::getline(lines, frame_text);
  std::optional<int64_t> frame;
  if (!frame_text.empty()) frame = std::strtoll(frame_text.c_str(), nullptr, 10);

  std::string stem;
  try {
    stem = penumbra::output_stem(input);
  } catch (const penumbra::InputError&) {
    const std::string s = std::filesystem::path(input).stem().string();
    if (!(s.empty() || s == "." || s == "..")) std::abort();  // a good stem refused
    return 0;
  }
  if (stem == "." || stem == ".." || stem.empty() || stem.find('/') != std::string::npos)
    std::abort();  // a stem that could leave the directory
  try {
    const std::string out = penumbra::expand_output_pattern(pattern, stem, frame);
    if (out != oracle(pattern, stem, frame)) std::abort();
    if (parent_steps(out) != parent_steps(pattern)) std::abort();  // escaped by substitution
    if (penumbra::expand_output_pattern(pattern, std::nullopt, std::nullopt) != pattern)
      std::abort();  // nothing to put in: the pattern itself
  } catch (const penumbra::InputError&) {
    if (!frame || (*frame <= penumbra::kMaxFrameNumber && *frame >= -penumbra::kMaxFrameNumber))
      std::abort();  // only an out-of-range frame may be refused
  }
  return 0;
}
