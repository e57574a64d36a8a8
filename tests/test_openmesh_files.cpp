// OpenMesh's own unit-test meshes (data/meshes/openmesh/): every one OpenMesh reads, Penumbra
// reads with OpenMesh's counts; the one OpenMesh refuses (an .om of a future version) is refused
// with its reason; point clouds are read (info, convert) and refused by the renderer, saying why.

#include <catch2/catch.hpp>

#include "penumbra/error.h"
#include "penumbra/mesh_io.h"
#include "test_util.h"

using namespace penumbra;

TEST_CASE("OpenMesh's unit-test meshes read with OpenMesh's counts", "[mesh][openmesh]") {
  // Vertices and faces as OpenMesh 9.0 reads them into a PolyMesh (the custom-property PLYs:
  // as OpenMesh's own unit tests assert, reading their custom properties).
  const struct {
    const char* file;
    size_t vertices, faces;
  } files[] = {
      {"cube-minimal-degenerated.obj", 8, 12},  // 14 face lines, 2 with < 3 distinct vertices
      {"cube-minimal-texCoords.obj", 8, 12},
      {"cube-minimal-texCoords3d.obj", 8, 12},
      {"cube-minimal-vertex-colors-after-vertex-definition.obj", 8, 12},
      {"cube-minimal-vertex-colors-as-vc-lines.obj", 8, 12},
      {"cube-minimal.obj", 8, 12},
      {"square_material.obj", 4, 1},
      {"square_material_texture.obj", 4, 1},
      {"cube-minimal-custom_props-binary.ply", 8, 6},
      {"cube-minimal-custom_props.ply", 8, 6},
      {"cube-minimal-extra-elements-binary.ply", 8, 6},
      {"cube-minimal-extra-elements.ply", 8, 6},
      {"cube-minimal-faceColors.ply", 8, 12},
      {"cube-minimal-normals.ply", 8, 6},
      {"cube-minimal-texCoords.ply", 8, 12},
      {"cube-minimal-vertexColors.ply", 8, 12},
      {"cube-minimal.ply", 8, 6},
      {"meshlab.ply", 8, 12},
      {"pointCloudBadEncoding.ply", 10, 0},
      {"pointCloudGoodEncoding.ply", 10, 0},
      {"sphere840.ply", 422, 840},
      {"cube1.off", 7526, 15048},
      {"cube_noisy.off", 7526, 15048},
      {"cube1Binary.stl", 7526, 15048},
      {"cube-minimal-texCoords.om", 8, 12},
      {"cube-minimal-vertexColors.om", 8, 12},
      {"cube-minimal.om", 8, 12},
      {"cube1_customProps.om", 7526, 15048},
      {"cube_poly_version_1_2.om", 8, 6},
      {"cube_poly_version_2_0.om", 8, 6},
      {"cube_tri_version_1_2.om", 8, 12},
      {"cube_tri_version_2_0.om", 8, 12},
      {"cube_tri_with_properties_2_1.om", 8, 12},
      {"cylinder.om", 66, 128},
  };
  for (const auto& f : files) {
    INFO(f.file);
    const std::string path = test::data_path(std::string("meshes/openmesh/") + f.file);
    PolygonMesh mesh;
    REQUIRE_NOTHROW(mesh = read_polygon_mesh(path));
    CHECK(mesh.vertex_count() == f.vertices);
    CHECK(mesh.face_count() == f.faces);
    if (f.faces == 0) {
      // A point cloud: the renderer says why it cannot use it.
      try {
        read_mesh(path);
        FAIL("a point cloud was rendered");
      } catch (const InputError& e) {
        CHECK(std::string(e.what()).find("a point cloud (10 vertices, no faces)") !=
              std::string::npos);
      }
    } else {
      CHECK(read_mesh(path).triangle_count() > 0);
    }
  }
  // The one OpenMesh itself refuses.
  try {
    read_polygon_mesh(test::data_path("meshes/openmesh/cube_tri_version_7_5.om"));
    FAIL("an .om file of version 7.5 was read");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("version 7.5") != std::string::npos);
  }
  // The degenerate OBJ says what it skipped; the material square has its Kd.
  MeshFileReport report;
  read_polygon_mesh(test::data_path("meshes/openmesh/cube-minimal-degenerated.obj"), &report);
  CHECK(report.skipped_faces == 2);
  const PolygonMesh square =
      read_polygon_mesh(test::data_path("meshes/openmesh/square_material.obj"));
  REQUIRE(square.materials.size() == 1);
  CHECK(square.materials[0].diffuse.x == Approx(0.5f));
  CHECK(square.materials[0].opacity == 1);
}
