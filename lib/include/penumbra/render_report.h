#pragma once
// A render's statistics as JSON: what `penumbra render --stats` writes and the Python module's
// `RenderResult.stats` holds, made in one place so that the two never differ.
//
//   penumbra::RunReport run;
//   run.scene = "data/scenes/default.json";
//   std::string json = penumbra::render_stats_json(result.stats, run);

#include <cstdint>
#include <string>
#include <vector>

#include "penumbra/load_times.h"
#include "penumbra/render.h"

namespace penumbra {

/// One process of a distributed render: what it did, waited and sent.
struct RankReport {
  int rank = 0;
  size_t tiles = 0;
  double busy_seconds = 0;      ///< its tiles' phase (wall clock, after its build)
  double waiting_seconds = 0;   ///< asking rank 0 for tiles (in its tiles' phase)
  double starting_seconds = 0;  ///< waiting, after its build, for the others to finish theirs
  uint64_t bytes_sent = 0;      ///< to rank 0: requests and pixels (rank 0: replies)
  uint64_t messages_sent = 0;
};

/// What the run spent around the render, which RenderStats does not see.
struct RunReport {
  std::string scene;          ///< the input as given
  double load_seconds = 0;    ///< reading the scene, wall clock
  LoadTimes load_parts;       ///< where loading it went (Scene::load_times)
  double output_seconds = 0;  ///< writing every output, side by side (wall clock)
  double display_transform_seconds = 0, exr_seconds = 0, display_image_seconds = 0;
  std::vector<RankReport> ranks;  ///< a distributed render's processes; empty otherwise
};

/// The statistics as an indented JSON object (docs/CLI.md lists its keys), ending in a newline.
std::string render_stats_json(const RenderStats& stats, const RunReport& run = {});

}  // namespace penumbra
