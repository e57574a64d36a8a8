// The world of one process: built without MPI (PENUMBRA_MPI off), a render is local (world.h).

#include "world.h"

namespace penumbra::app {

World::World() = default;
World::~World() = default;

int World::sum(int value) {
  return value;
}

std::vector<std::string> World::gather_all(const std::string& mine) {
  return {mine};
}

void World::barrier() {}

int World::abort(int code) {
  return code;
}

RenderResult World::render(const Scene& scene, RenderParams params, std::vector<RankStats>*) {
  return penumbra::render(scene, params);
}

}  // namespace penumbra::app
