#pragma once
// Output names made from a pattern: `{stem}` stands for the input's file name without its
// extension, the last run of `#` for the frame number, zero-padded to the run's length.
//
//   expand_output_pattern("thumbs/{stem}_####.png", "bunny", 7)  ->  "thumbs/bunny_0007.png"
//
// The pattern is scanned once: text put in (a stem that holds `{stem}` or `#`) is never scanned
// again, so an input named `{stem}.obj` or `h#.obj` is just a name.

#include <cstdint>
#include <optional>
#include <string>

namespace penumbra {

/// The largest frame number (either sign) a pattern takes.
constexpr int64_t kMaxFrameNumber = 2147483647;

/// `pattern` with `{stem}` replaced by `stem` (when given) and its last run of `#` by `frame`
/// (when given; a negative frame gets a '-' before its padded digits). Throws InputError when
/// `frame` is beyond +-kMaxFrameNumber.
std::string expand_output_pattern(const std::string& pattern,
                                  const std::optional<std::string>& stem,
                                  std::optional<int64_t> frame);

/// The stem of `input` as `{stem}` uses it: its file name without the last extension. Throws
/// InputError naming `input` when the stem could not name a file by itself: empty, "." or ".."
/// (an input named "...obj" would otherwise write outside the pattern's directory).
std::string output_stem(const std::string& input);

/// True when `pattern` holds `{stem}`, or a `#` (a frame placeholder).
bool pattern_has_stem(const std::string& pattern);
bool pattern_has_frame(const std::string& pattern);

}  // namespace penumbra
