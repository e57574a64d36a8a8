#include "penumbra/output_pattern.h"

#include <cstdlib>
#include <filesystem>

#include "penumbra/error.h"

namespace penumbra {
namespace {
constexpr const char kStem[] = "{stem}";
constexpr size_t kStemLength = sizeof kStem - 1;
}  // namespace

std::string expand_output_pattern(const std::string& pattern,
                                  const std::optional<std::string>& stem,
                                  std::optional<int64_t> frame) {
  // The frame's run: the last run of # in the pattern itself.
  size_t run_begin = std::string::npos, run_end = std::string::npos;
  if (frame) {
    if (*frame > kMaxFrameNumber || *frame < -kMaxFrameNumber)
      throw InputError("frame " + std::to_string(*frame) + " is beyond +-" +
                       std::to_string(kMaxFrameNumber));
    run_end = pattern.find_last_of('#');
    if (run_end != std::string::npos) {
      run_begin = run_end;
      while (run_begin > 0 && pattern[run_begin - 1] == '#') --run_begin;
      ++run_end;
    }
  }
  std::string out;
  out.reserve(pattern.size() + (stem ? stem->size() : 0) + 16);
  for (size_t i = 0; i < pattern.size();) {
    if (i == run_begin) {
      std::string digits = std::to_string(std::llabs(*frame));
      const size_t width = run_end - run_begin;
      if (digits.size() < width) digits.insert(0, width - digits.size(), '0');
      if (*frame < 0) out += '-';
      out += digits;
      i = run_end;
    } else if (stem && pattern.compare(i, kStemLength, kStem) == 0) {
      out += *stem;
      i += kStemLength;
    } else {
      out += pattern[i++];
    }
  }
  return out;
}

std::string output_stem(const std::string& input) {
  const std::string stem = std::filesystem::path(input).stem().string();
  if (stem.empty() || stem == "." || stem == "..")
    throw InputError(input, "",
                     "its stem '" + stem + "' cannot name an output ({stem}): rename the file");
  return stem;
}

bool pattern_has_stem(const std::string& pattern) {
  return pattern.find(kStem) != std::string::npos;
}

bool pattern_has_frame(const std::string& pattern) {
  return pattern.find('#') != std::string::npos;
}

}  // namespace penumbra
