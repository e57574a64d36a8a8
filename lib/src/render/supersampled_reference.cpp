#include "supersampled_reference.h"

#include <cmath>
#include <set>

#include "../backend/ray_queries.h"

namespace penumbra::renderer {

SupersampledReference supersampled_reference(const Scene& scene, RenderParams params, int factor) {
  Camera camera = scene.camera;
  const double aspect = double(camera.width) / double(camera.height);
  if (params.width) camera.width = *params.width;
  if (params.height) camera.height = *params.height;
  if (params.width && !params.height) camera.height = int(std::lround(*params.width / aspect));
  if (params.height && !params.width) camera.width = int(std::lround(*params.height * aspect));
  const int W = camera.width, H = camera.height;
  params.width = W * factor, params.height = H * factor;
  params.pixel_samples = 1;
  const Image fine = render(scene, params).image;

  SupersampledReference ref;
  ref.image = Image(W, H);
  const float inv = 1.0f / float(factor * factor);
  for (const char* name : {"R", "G", "B", "A"}) {
    const std::vector<float>& from = fine.at(name).values;
    std::vector<float>& to = ref.image.add_channel(name).values;
    for (int y = 0; y < H * factor; ++y)
      for (int x = 0; x < W * factor; ++x)
        to[size_t(y / factor) * size_t(W) + size_t(x / factor)] +=
            from[size_t(y) * size_t(W * factor) + size_t(x)] * inv;
  }

  // The meshes each fine pixel's ray hits (-1: none), as the renderer's camera rays see them.
  Camera fine_camera = camera;
  fine_camera.width = W * factor, fine_camera.height = H * factor;
  const backend::RayQueries rays(scene);
  backend::QueryCounters counters;
  ref.silhouette.assign(size_t(W) * size_t(H), 0);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      std::set<int64_t> seen;
      for (int sy = 0; sy < factor; ++sy)
        for (int sx = 0; sx < factor; ++sx) {
          const Vec3 d = fine_camera.ray_direction(float(x * factor + sx) + 0.5f,
                                                   float(y * factor + sy) + 0.5f);
          const auto hit = rays.intersect(backend::Ray{camera.position, d, 0, INFINITY}, counters);
          seen.insert(hit ? int64_t(hit->mesh) : -1);
        }
      ref.silhouette[size_t(y) * size_t(W) + size_t(x)] = seen.size() > 1;
    }
  return ref;
}

double masked_rmse(const Image& test, const Image& reference, const std::vector<uint8_t>& mask,
                   uint8_t want) {
  double sum = 0;
  size_t count = 0;
  for (const char* name : {"R", "G", "B"}) {
    const std::vector<float>& a = test.at(name).values;
    const std::vector<float>& b = reference.at(name).values;
    for (size_t i = 0; i < mask.size(); ++i)
      if (mask[i] == want) sum += double(a[i] - b[i]) * double(a[i] - b[i]), ++count;
  }
  return count ? std::sqrt(sum / double(count)) : 0;
}

}  // namespace penumbra::renderer
