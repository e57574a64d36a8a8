#pragma once
// The render's own settings in one table, as each integrator's parameters are
// (penumbra/parameters.h): the image's size, its camera samples, mirror bounces, the shadow
// terminator fix, the threads and tiles, the BVH's quality. The command line (--flag, its
// --help line and its check), Python's render() keywords and a scene file's "reflection_depth"
// all come from it, so a setting is declared once (lib/src/render/render_settings.cpp).
//
//   penumbra::RenderParams params;
//   penumbra::set_render_setting(params, "pixel_samples", int64_t(4), "pixel_samples=");
//   for (const penumbra::ParameterInfo& s : penumbra::render_settings())
//     std::printf("--%s  %s (default %s)\n", s.flag().c_str(), s.help.c_str(),
//                 s.default_text.c_str());

#include <string>
#include <vector>

#include "penumbra/parameters.h"
#include "penumbra/render.h"

namespace penumbra {

/// Every render setting: its key (Python's keyword; the flag is the key with dashes), kind,
/// range, default and help. The seed and the quality goal are apart: the seed takes every
/// 64-bit value, and a goal is --target-error or --budget.
const std::vector<ParameterInfo>& render_settings();

/// The row of `key`, or null when no render setting has it.
const ParameterInfo* find_render_setting(const std::string& key);

/// Sets `key` in `params` from `value`, converted to the row's kind as an integrator parameter
/// is ("4" for an integer, "off" for a boolean, "low" for a choice). Throws InputError naming
/// `where` ("--threads", "threads=") for a value of another kind or out of range, and
/// InputError for a key no row has.
void set_render_setting(RenderParams& params, const std::string& key, const ParameterValue& value,
                        const std::string& where);

}  // namespace penumbra
