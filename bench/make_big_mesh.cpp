// make_big_mesh: the 2-3M-triangle benchmark mesh, made from a smaller one by one step of
// OpenMesh's sqrt(3) subdivision (each triangle becomes three, so the 871k dragon becomes 2.6M).
// bench/fetch-assets runs it and checks the result's hash; the output is a binary PLY.
//   make_big_mesh IN.ply OUT.ply

#include <OpenMesh/Core/IO/MeshIO.hh>  // must precede the mesh kernel include
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/Sqrt3T.hh>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_big_mesh IN OUT.ply\n");
    return 2;
  }
  using Mesh = OpenMesh::TriMesh_ArrayKernelT<>;
  Mesh mesh;
  if (!OpenMesh::IO::read_mesh(mesh, argv[1])) {
    std::fprintf(stderr, "make_big_mesh: cannot read %s\n", argv[1]);
    return 1;
  }
  OpenMesh::Subdivider::Uniform::Sqrt3T<Mesh> sqrt3;
  sqrt3.attach(mesh);
  sqrt3(1);
  sqrt3.detach();
  OpenMesh::IO::Options binary = OpenMesh::IO::Options::Binary;
  if (!OpenMesh::IO::write_mesh(mesh, argv[2], binary)) {
    std::fprintf(stderr, "make_big_mesh: cannot write %s\n", argv[2]);
    return 1;
  }
  std::printf("%s: %zu vertices, %zu triangles\n", argv[2], size_t(mesh.n_vertices()),
              size_t(mesh.n_faces()));
  return 0;
}
