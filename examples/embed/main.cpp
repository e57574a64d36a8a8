// Penumbra inside another program: load a mesh, add a linear light in code, render with the
// adaptive integrator, write a display PNG through OpenColorIO.
//
//   embed MESH OUT.png [WIDTH HEIGHT]

#include <cstdio>
#include <cstdlib>
#include <string>

#include "penumbra/color/image_io.h"
#include "penumbra/color/output_transform.h"
#include "penumbra/penumbra.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s MESH OUT.png [WIDTH HEIGHT]\n", argv[0]);
    return 2;
  }
  try {
    // The mesh, on a ground plane, with a camera that frames it.
    penumbra::Scene scene;
    const uint32_t clay = scene.add_material({"clay", {0.75f, 0.6f, 0.5f}, {0, 0, 0}});
    const uint32_t floor = scene.add_material({"floor", {0.7f, 0.7f, 0.7f}, {0, 0, 0}});
    penumbra::TriangleMesh mesh = penumbra::read_mesh(argv[1]);
    const penumbra::Bounds3 b = mesh.bounds();
    scene.add_mesh(std::move(mesh), clay, argv[1]);
    const float r = b.radius();
    const penumbra::Vec3 c = b.center();
    scene.add_mesh(penumbra::make_quad_mesh({c.x - 5 * r, b.lo.y, c.z - 5 * r}, {0, 0, 10 * r},
                                            {10 * r, 0, 0}),
                   floor, "floor");

    // A tube light above and to the left, as long as the mesh is wide.
    const penumbra::Vec3 a{c.x - 1.5f * r, b.hi.y + 1.5f * r, c.z - r};
    const penumbra::Vec3 end{c.x - 1.5f * r, b.hi.y + 1.5f * r, c.z + r};
    penumbra::LinearLight light{a, end, {1, 1, 1}};
    // Bright enough that the floor under the mesh would be lit to its albedo.
    const float e =
        penumbra::luminance(penumbra::linear_irradiance(light, {c.x, b.lo.y, c.z}, {0, 1, 0}));
    light.intensity = penumbra::Vec3{1.0f, 0.95f, 0.85f} * float(penumbra::kPi / e);
    scene.add_light(light);

    const int width = argc > 4 ? std::atoi(argv[3]) : 320,
              height = argc > 4 ? std::atoi(argv[4]) : 240;
    scene.camera = penumbra::Camera::framing(b, width, height);

    penumbra::RenderParams params;
    params.settings.type = "adaptive";
    params.settings.set("noise_threshold", 0.5);
    params.threads = 0;  // every core
    params.progress = [](size_t done, size_t total) {
      if (done == total) std::fprintf(stderr, "rendered %zu tiles\n", total);
    };
    const penumbra::RenderResult result = penumbra::render(scene, params);

    penumbra::color::OutputTransformParams display;
    display.config = std::string(PENUMBRA_DATA_DIR) + "/ocio/config.ocio";
    const penumbra::color::OutputTransform transform(display);  // sRGB / Standard
    penumbra::color::write_png(argv[2], result.image.width, result.image.height,
                               transform.to_8bit(result.image));
    std::printf("%s: %dx%d, %.1f visibility tests per pixel, %s\n", argv[2], result.image.width,
                result.image.height,
                double(result.stats.visibility_tests) / (double(width) * height),
                transform.description().c_str());
    return 0;
  } catch (const penumbra::Error& e) {
    std::fprintf(stderr, "embed: %s\n", e.what());
    return 1;
  }
}
