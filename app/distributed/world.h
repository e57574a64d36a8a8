#pragma once
// A render across processes with MPI (mpirun -n N penumbra render ...). Every rank loads the
// scene itself (shared storage, the HPC norm); rank 0 hands out tiles as ranks ask for them (a
// slow node does fewer), renders tiles too, gathers the others' pixels and alone writes the
// outputs, as one set, as a single process does. Tiles are deterministic, so the image is bit
// for bit the single-process one. MPI lives in this folder only; without it (the build option
// PENUMBRA_MPI off, or no mpirun) a render is one process, as ever.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "penumbra/render.h"
#include "penumbra/render_report.h"

namespace penumbra::app {

/// What a rank did in a distributed render (rank 0's statistics list them all).
using RankStats = RankReport;

/// This process's place among the ranks: one when not run by mpirun (or built without MPI).
class World {
 public:
  /// Joins the MPI job when there is one of more than one rank (MPI_Init_thread), else is a
  /// world of one. Throws Error when MPI cannot give the thread support it needs.
  World();
  ~World();  // MPI_Finalize
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool distributed() const { return size_ > 1; }

  /// Renders `scene` across the ranks: on rank 0 the whole image and every rank's statistics
  /// summed (`ranks` lists each); on the others an image holding only their tiles. Every rank
  /// calls it with the same scene and parameters. `progress` (rank 0) gets the tiles handed out.
  RenderResult render(const Scene& scene, RenderParams params, std::vector<RankStats>* ranks);

  /// The sum of `value` over the ranks, on every rank (a barrier: all have got here).
  int sum(int value);

  /// Every rank's `mine`, by rank, on every rank (a barrier too).
  std::vector<std::string> gather_all(const std::string& mine);

  /// Waits until every rank has got here.
  void barrier();

  /// Ends the whole job after an error on this rank (MPI_Abort): the other ranks stop too, and
  /// mpirun exits non-zero. Returns `code` when not distributed.
  int abort(int code);

 private:
  int rank_ = 0, size_ = 1;
};

}  // namespace penumbra::app
