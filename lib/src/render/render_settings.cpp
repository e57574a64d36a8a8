// The render settings' table (penumbra/render_settings.h): each row's description and where
// its value goes in RenderParams.

#include "penumbra/render_settings.h"

#include <functional>

#include "../integrator/parameter_table.h"
#include "penumbra/error.h"

namespace penumbra {
namespace {

struct Row {
  ParameterInfo info;
  std::function<void(RenderParams&, const ParameterInfo&, const GivenParameter&)> set;
};

ParameterInfo integer_row(const char* key, int min, int max, const std::string& default_text,
                          const char* help) {
  return {key, ParameterKind::integer, double(min), double(max), {}, default_text, help};
}

const std::vector<Row>& rows() {
  using integrator::read_boolean;
  using integrator::read_choice;
  using integrator::read_integer;
  static const std::vector<Row> all = {
      {integer_row("width", 1, RenderLimits::kMaxResolution, "the scene's",
                   "image width (given alone, the height keeps the aspect ratio)"),
       [](RenderParams& p, const ParameterInfo& i, const GivenParameter& g) {
         p.width = int(read_integer(i, g));
       }},
      {integer_row("height", 1, RenderLimits::kMaxResolution, "the scene's",
                   "image height (given alone, the width keeps the aspect ratio)"),
       [](RenderParams& p, const ParameterInfo& i, const GivenParameter& g) {
         p.height = int(read_integer(i, g));
       }},
      {integer_row("pixel_samples", 1, RenderParams::kMaxPixelSamples,
                   std::to_string(RenderParams::kDefaultPixelSamples),
                   "camera samples in a pixel on an edge (adaptive anti-aliasing, box filter; "
                   "1: off)"),
       [](RenderParams& p, const ParameterInfo& i, const GivenParameter& g) {
         p.pixel_samples = int(read_integer(i, g));
       }},
      {{"terminator_offset",
        ParameterKind::boolean,
        0,
        0,
        {},
        "on",
        "on: shadow rays start on the smooth surface the vertex normals describe, so low-poly "
        "smooth meshes show no faceted self-shadow (Hanika 2021); off: on the triangles"},
       [](RenderParams& p, const ParameterInfo& i, const GivenParameter& g) {
         p.terminator_offset = read_boolean(i, g);
       }},
      {integer_row("reflection_depth", 0, RenderLimits::kMaxReflectionDepth, "the scene's, else 1",
                   "mirror bounces"),
       [](RenderParams& p, const ParameterInfo& i, const GivenParameter& g) {
         p.settings.reflection_depth = int(read_integer(i, g));
       }},
      {integer_row("threads", 0, RenderParams::kMaxThreads, "0: all cores", "render threads"),
       [](RenderParams& p, const ParameterInfo& i, const GivenParameter& g) {
         p.threads = int(read_integer(i, g));
       }},
      {integer_row("tile_size", 1, 1024, "16",
                   "pixels per tile side (rounded up to a multiple of 8 and of the "
                   "integrator's blocks; the image does not depend on it)"),
       [](RenderParams& p, const ParameterInfo& i, const GivenParameter& g) {
         p.tile_size = int(read_integer(i, g));
       }},
      {{"bvh_quality",
        ParameterKind::choice,
        0,
        0,
        {"auto", "low", "medium", "high"},
        "auto",
        "BVH build quality; auto: low when the triangles outnumber half the pixels times the "
        "lights, else medium"},
       [](RenderParams& p, const ParameterInfo& i, const GivenParameter& g) {
         p.bvh_quality = *bvh_quality_named(read_choice(i, g));
       }},
  };
  return all;
}

}  // namespace

const std::vector<ParameterInfo>& render_settings() {
  static const std::vector<ParameterInfo> infos = [] {
    std::vector<ParameterInfo> out;
    for (const Row& r : rows()) out.push_back(r.info);
    return out;
  }();
  return infos;
}

const ParameterInfo* find_render_setting(const std::string& key) {
  for (const ParameterInfo& info : render_settings())
    if (info.key == key) return &info;
  return nullptr;
}

void set_render_setting(RenderParams& params, const std::string& key, const ParameterValue& value,
                        const std::string& where) {
  for (const Row& r : rows())
    if (r.info.key == key) return r.set(params, r.info, GivenParameter{value, "", where, ""});
  throw InputError("", where, "no render setting is called '" + key + "'");
}

}  // namespace penumbra
