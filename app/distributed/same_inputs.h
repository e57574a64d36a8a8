#pragma once
// Before a distributed render, the ranks agree on what they loaded. Each rank loads the scene
// itself from shared storage, and storage out of sync (a file rewritten on one node, a stale
// cache on another) would give an image stitched from different scenes with exit 0. So every
// rank reports a digest of each file it read, or its load error, and rank 0 names the first rank
// that differs, and the file, before any tile is rendered; a rank's bad input is then said as
// that rank's error rather than as a cancel of the others.

#include <string>
#include <vector>

#include "penumbra/scene.h"

namespace penumbra::app {

/// This rank's report: `error` when its load failed, else each of the scene's files with a
/// digest (FNV-1a, 64 bits) of its contents.
std::string load_report(const Scene* scene, const std::string& error);

/// The ranks' reports (by rank) compared with rank 0's: the first failure or disagreement, as a
/// message naming the rank (and the file), or empty when all loaded the same.
std::string load_disagreement(const std::vector<std::string>& reports);

}  // namespace penumbra::app
