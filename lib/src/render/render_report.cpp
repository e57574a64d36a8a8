// The statistics' JSON: every field of RenderStats, with the run's load and output times and a
// distributed render's ranks, under the names docs/CLI.md gives.

#include "penumbra/render_report.h"

#include <nlohmann/json.hpp>

#include <variant>

namespace penumbra {
namespace {

nlohmann::json parameter_json(const ParameterValue& v) {
  return std::visit([](const auto& x) { return nlohmann::json(x); }, v);
}

}  // namespace

std::string render_stats_json(const RenderStats& s, const RunReport& run) {
  const LoadTimes& load_parts = run.load_parts;
  nlohmann::json j = {
      {"scene", run.scene},
      {"integrator", s.integrator},
      {"width", s.width},
      {"height", s.height},
      {"seed", s.seed},
      {"reflection_depth", s.reflection_depth},
      {"threads", s.threads},
      {"triangles", s.triangles},
      {"bvh_quality", s.bvh_quality},
      {"visibility_tests", s.visibility_tests},
      {"visibility_tests_per_pixel", double(s.visibility_tests) / (double(s.width) * s.height)},
      {"camera_rays", s.camera_rays},
      {"reflection_rays", s.reflection_rays},
      {"pixel_samples", s.pixel_samples},
      {"supersampled_pixels", s.supersampled_pixels},
      {"extra_shaded_points", s.extra_shaded_points},
      {"seconds",
       {{"load", run.load_seconds},
        {"load_parts",
         {{"parse", load_parts.parse},
          {"checks", load_parts.checks},
          {"transfer", load_parts.transfer},
          {"prepare", load_parts.prepare}}},
        {"build", s.build_seconds},
        {"render", s.render_seconds},
        {"output", run.output_seconds},
        {"output_parts",
         {{"display_transform", run.display_transform_seconds},
          {"exr", run.exr_seconds},
          {"png", run.display_image_seconds}}}}},
      {"thread_seconds",
       {{"tracing", s.trace_thread_seconds},
        {"shadow_rays", s.shadow_thread_seconds},
        {"estimating", s.estimate_thread_seconds},
        {"shafts", double(s.counter("shaft_nanoseconds")) * 1e-9}}},
      {"ns_per_visibility_test", s.ns_per_visibility_test()},
      {"warnings", s.warnings}};
  // Occlusion queries by width, and how full they went out.
  nlohmann::json& widths = j["occlusion_queries"] = nlohmann::json::array();
  for (const QueryWidthStats& w : s.query_widths)
    widths.push_back({{"width", w.width},
                      {"queries", w.queries},
                      {"active_lanes", w.active_lanes},
                      {"lane_occupancy", w.occupancy()}});
  // A distributed render's ranks: what each did, waited and sent.
  if (!run.ranks.empty()) {
    nlohmann::json& list = j["ranks"] = nlohmann::json::array();
    for (const RankReport& r : run.ranks)
      list.push_back({{"rank", r.rank},
                      {"tiles", r.tiles},
                      {"busy_seconds", r.busy_seconds},
                      {"waiting_seconds", r.waiting_seconds},
                      {"starting_seconds", r.starting_seconds},
                      {"bytes_sent", r.bytes_sent},
                      {"messages_sent", r.messages_sent}});
  }
  // The quality pilot: the goal, what it chose, its trials.
  if (s.pilot) {
    const QualityPilotStats& p = *s.pilot;
    nlohmann::json trials = nlohmann::json::array();
    for (const QualityPilotStats::Trial& t : p.trials) {
      nlohmann::json trial = {{p.parameter, t.value}, {"tests_per_pixel", t.tests_per_pixel}};
      if (t.error >= 0) trial["error"] = t.error;
      trials.push_back(trial);
    }
    j["pilot"] = {
        {"goal", p.goal},
        {"goal_value", p.goal_value},
        {"parameter", p.parameter},
        {"value", p.value},
        {"predicted", p.predicted},
        {"tiles", p.tiles},
        {"pixels", p.pixels},
        {"visibility_tests", p.visibility_tests},
        {"visibility_tests_per_pixel", double(p.visibility_tests) / (double(s.width) * s.height)},
        {"seconds", p.seconds},
        {"trials", trials}};
    if (!p.waves.empty()) {
      nlohmann::json& waves = j["pilot"]["waves"] = nlohmann::json::array();
      for (const QualityPilotStats::Wave& w : p.waves)
        waves.push_back({{p.parameter, w.value},
                         {"pixels", w.pixels},
                         {"visibility_tests", w.visibility_tests},
                         {"tests_per_pixel", double(w.visibility_tests) / double(w.pixels)}});
    }
  }
  // The integrator's parameters and counters, under its name.
  nlohmann::json& own = j[s.integrator] = nlohmann::json::object();
  for (const auto& [key, value] : s.parameters) own[key] = parameter_json(value);
  for (const auto& [name, value] : s.counters) own[name] = value;
  return j.dump(2) + "\n";
}

}  // namespace penumbra
