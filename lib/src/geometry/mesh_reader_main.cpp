// penumbra-read-mesh: the helper program that reads one mesh file with OpenMesh for the geometry
// stage (isolated_read.h). Not meant to be run by hand.

#include "isolated_read.h"

int main(int argc, char** argv) {
  return penumbra::geometry::mesh_reader_main(argc, argv);
}
