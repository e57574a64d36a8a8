#include "tile_renderer.h"

#include <algorithm>
#include <cassert>
#include <optional>

#include "../integrator/sampler.h"
#include "penumbra/irradiance.h"

namespace penumbra::renderer {
namespace {

// Surfaces shaded per pixel beyond its centre's: a pixel corner where more meet is rare, and its
// remaining samples take the nearest shaded surface.
constexpr int kMaxExtraLayers = 3;
// The sub-pixel positions' own seed purpose, apart from the estimators' (light and bounce).
constexpr uint32_t kPixelSamplePurpose = 0xaa5a0000u;
// How far (in pixels) a centre looks for another surface: 1 compares with the 8 neighbours.
constexpr int kEdgeReach = 1;

SurfaceKey::Hit key_hit(const integrator::ShadingPoint& p) {
  return p.valid ? SurfaceKey::Hit{true, p.mesh, p.position, p.geometric_normal}
                 : SurfaceKey::Hit{};
}

}  // namespace

TileRenderer::Output TileRenderer::Output::channels_of(Image& image) {
  return {image.add_channel("R").values.data(),
          image.add_channel("G").values.data(),
          image.add_channel("B").values.data(),
          image.add_channel("A").values.data(),
          image.add_channel("visibility.tests").values.data(),
          image.add_channel("visibility.fraction", 1.0f).values.data(),
          image.add_channel("visibility.noise").values.data()};
}

TileRenderer::Output TileRenderer::Output::window(size_t offset, int row, int x, int y) const {
  return {R + offset,        G + offset,     B + offset, A + offset, tests + offset,
          fraction + offset, noise + offset, row,        x,          y};
}

TileRenderer::TileRenderer(const Scene& scene, const backend::RayQueries& rays,
                           const integrator::DirectLightEstimator& estimator,
                           const TileSettings& settings, const std::atomic<bool>* cancel)
    : scene_(scene), rays_(rays), estimator_(estimator), settings_(settings), cancel_(cancel) {
  for (const Light& light : scene.lights)
    if (light_is_visible(light)) visible_lights_.push_back(lights::make_light_model(light));
}

void TileRenderer::render(int x0, int y0, int w, int h, const Output& out,
                          TileCounters& counters) const {
  const size_t n = size_t(w) * size_t(h);
  const Camera& camera = settings_.camera;
  std::vector<Vec3> centres(n);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      centres[size_t(y) * size_t(w) + size_t(x)] =
          camera.ray_direction(float(x0 + x) + 0.5f, float(y0 + y) + 0.5f);
  Layer layer;
  shade(x0, y0, w, h, centres, nullptr, 0, layer, counters);
  if (settings_.pixel_samples > 1) antialias(x0, y0, w, h, layer, counters);

  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * size_t(w) + size_t(x);
      const size_t o =
          size_t(y0 + y - out.y_origin) * size_t(out.stride ? out.stride : camera.width) +
          size_t(x0 + x - out.x_origin);
      out.R[o] = layer.radiance[i].x, out.G[o] = layer.radiance[i].y,
      out.B[o] = layer.radiance[i].z;
      out.A[o] = layer.alpha[i];
      out.tests[o] = float(layer.tests[i]);
      out.fraction[o] = layer.fraction[i];
      out.noise[o] = layer.noise[i];
    }
}

void TileRenderer::shade(int x0, int y0, int w, int h, const std::vector<Vec3>& directions,
                         const std::vector<uint8_t>* active, int layer, Layer& out,
                         TileCounters& counters) const {
  const size_t n = size_t(w) * size_t(h);
  std::vector<integrator::ShadingPoint> points(n);
  std::vector<integrator::DirectLight> light(n);
  std::vector<Vec3> throughput(n, Vec3{1, 1, 1}), direction = directions;
  std::vector<SurfaceMaterial> material(n);
  out.radiance.assign(n, Vec3{});
  out.direct.assign(n, Vec3{});
  out.alpha.assign(n, 0);
  out.fraction.assign(n, 1);
  out.noise.assign(n, 0);
  out.tests.assign(n, 0);
  out.key.assign(n, SurfaceKey{});

  // Camera rays in packets of 16 (a row of the tile: coherent).
  std::vector<size_t> traced;
  traced.reserve(n);
  for (size_t i = 0; i < n; ++i)
    if (!active || (*active)[i]) traced.push_back(i);
  for (size_t start = 0; start < traced.size(); start += 16) {
    const int count = int(std::min<size_t>(16, traced.size() - start));
    backend::Ray rays[16];
    integrator::ShadingPoint hit_points[16];
    SurfaceMaterial hit_materials[16];
    bool hit[16];
    for (int k = 0; k < count; ++k)
      rays[k] = backend::Ray{settings_.camera.position, direction[traced[start + size_t(k)]], 0,
                             INFINITY};
    trace(rays, count, hit_points, hit_materials, hit, counters);
    for (int k = 0; k < count; ++k) {
      const size_t i = traced[start + size_t(k)];
      points[i] = hit_points[k];
      material[i] = hit_materials[k];
      if (hit[k] || material[i].light) out.alpha[i] = 1;
      if (!hit[k])
        out.radiance[i] = material[i].light ? material[i].emission : escaped(direction[i]);
      out.key[i].primary = key_hit(points[i]);
    }
  }

  for (int bounce = 0;; ++bounce) {
    integrator::PointGrid grid{x0, y0, w, h, bounce, layer, points.data(), cancel_};
    std::fill(light.begin(), light.end(), integrator::DirectLight{});
    estimator_.estimate(grid, settings_.seed, counters.estimator, light.data());
    bool any_reflection = false;
    for (size_t i = 0; i < n; ++i) {
      if (!points[i].valid) continue;
      const Vec3 albedo = material[i].albedo;
      // The filter (below) swaps the diffuse part for each sample's own: `direct` is that part;
      // the specular reflection is the shaded point's for all its pixel's samples.
      const Vec3 diffuse = albedo * light[i].irradiance * float(1.0 / kPi);
      out.radiance[i] += throughput[i] * (diffuse + light[i].specular + material[i].emission);
      out.tests[i] += light[i].visibility_tests;
      if (bounce == 0) {
        out.direct[i] = diffuse;
        out.fraction[i] = light[i].unoccluded > 0 ? light[i].visible / light[i].unoccluded : 1.0f;
        out.noise[i] = light[i].noise;
      }
      any_reflection |= bounce < settings_.reflection_depth && is_mirror(material[i].index);
    }
    if (!any_reflection) break;

    for (size_t i = 0; i < n; ++i) {
      integrator::ShadingPoint& p = points[i];
      if (!p.valid) continue;
      p.valid = false;
      Vec3 reflected;
      if (bounce >= settings_.reflection_depth || !is_mirror(material[i].index) ||
          !reflect(p, direction[i], reflected))
        continue;
      ++counters.reflection_rays;
      throughput[i] = throughput[i] * scene_.materials[material[i].index].mirror;
      direction[i] = reflected;
      if (!trace(backend::Ray{p.shadow_origin, reflected, 0, INFINITY}, p, material[i], counters))
        out.radiance[i] +=
            throughput[i] * (material[i].light ? material[i].emission : escaped(reflected));
      if (bounce == 0) out.key[i].reflected = key_hit(p);
    }
  }
}

std::vector<std::optional<SurfaceKey>> TileRenderer::key_ring(int x0, int y0, int w, int h,
                                                              const Layer& centre,
                                                              TileCounters& counters) const {
  const Camera& camera = settings_.camera;
  const int R = kEdgeReach, rw = w + 2 * R;
  std::vector<std::optional<SurfaceKey>> ring(size_t(rw) * size_t(h + 2 * R));
  auto at = [&](int x, int y) -> std::optional<SurfaceKey>& {
    return ring[size_t(y + R) * size_t(rw) + size_t(x + R)];
  };
  std::vector<Vec3> ring_directions;
  std::vector<std::pair<int, int>> ring_pixels;
  for (int y = -R; y < h + R; ++y)
    for (int x = -R; x < w + R; ++x) {
      const int px = x0 + x, py = y0 + y;
      if (px < 0 || py < 0 || px >= camera.width || py >= camera.height) continue;
      if (x >= 0 && y >= 0 && x < w && y < h) {
        at(x, y) = centre.key[size_t(y) * size_t(w) + size_t(x)];
        continue;
      }
      ring_directions.push_back(camera.ray_direction(float(px) + 0.5f, float(py) + 0.5f));
      ring_pixels.push_back({x, y});
    }
  // The ring's camera rays in packets, along its rows and columns.
  const size_t m = ring_directions.size();
  std::vector<SurfaceKey> keys(m);
  std::vector<integrator::ShadingPoint> points(m);
  std::vector<SurfaceMaterial> materials(m);
  trace_keys(ring_directions.data(), int(m), counters, keys.data(), points.data(),
             materials.data());
  for (size_t k = 0; k < m; ++k) at(ring_pixels[k].first, ring_pixels[k].second) = keys[k];
  return ring;
}

std::vector<TileRenderer::EdgePixel> TileRenderer::edge_pixels(
    int x0, int y0, int w, int h, const std::vector<std::optional<SurfaceKey>>& ring,
    TileCounters& counters) const {
  const Camera& camera = settings_.camera;
  const int R = kEdgeReach, rw = w + 2 * R, N = settings_.pixel_samples;
  auto at = [&](int x, int y) -> const std::optional<SurfaceKey>& {
    return ring[size_t(y + R) * size_t(rw) + size_t(x + R)];
  };
  std::vector<EdgePixel> edges;
  std::vector<Vec3> directions(static_cast<size_t>(N));
  std::vector<SurfaceKey> keys(static_cast<size_t>(N));
  std::vector<integrator::ShadingPoint> points(static_cast<size_t>(N));
  std::vector<SurfaceMaterial> materials(static_cast<size_t>(N));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const SurfaceKey& here = *at(x, y);
      bool edge = false;
      for (int dy = -R; dy <= R && !edge; ++dy)
        for (int dx = -R; dx <= R && !edge; ++dx) {
          const auto& there = at(x + dx, y + dy);
          edge = there && !same_surface(here, *there);
        }
      if (!edge) continue;
      if (cancelled()) return edges;
      const int px = x0 + x, py = y0 + y;
      EdgePixel e{size_t(y) * size_t(w) + size_t(x), std::vector<EdgeSample>(size_t(N))};
      const uint64_t seed =
          integrator::pixel_seed(settings_.seed, uint32_t(px), uint32_t(py), kPixelSamplePurpose);
      // The pixel's samples traced together: a packet of coherent rays.
      for (int s = 0; s < N; ++s) {
        const integrator::Sample2 u = integrator::sobol2(uint32_t(s), seed);
        directions[size_t(s)] = camera.ray_direction(float(px) + u.u, float(py) + u.v);
      }
      trace_keys(directions.data(), N, counters, keys.data(), points.data(), materials.data());
      for (int s = 0; s < N; ++s) {
        EdgeSample& sample = e.samples[size_t(s)];
        sample.direction = directions[size_t(s)];
        sample.key = keys[size_t(s)];
        sample.point = points[size_t(s)];
        sample.material = materials[size_t(s)];
        if (same_surface(sample.key, here)) sample.layer = 0;
      }
      edges.push_back(std::move(e));
    }
  return edges;
}

void TileRenderer::shade_layers(int x0, int y0, int w, int h, std::vector<EdgePixel>& edges,
                                std::vector<Layer>& layers, TileCounters& counters) const {
  const size_t n = size_t(w) * size_t(h);
  for (int l = 1; l <= kMaxExtraLayers; ++l) {
    std::vector<uint8_t> active(n, 0);
    std::vector<Vec3> directions(n);
    bool any = false;
    for (const EdgePixel& e : edges)
      for (const EdgeSample& sample : e.samples)
        if (sample.layer < 0) {
          active[e.index] = 1, directions[e.index] = sample.direction, any = true;
          ++counters.extra_shaded_points;
          break;
        }
    if (!any || cancelled()) break;
    shade(x0, y0, w, h, directions, &active, l, layers[size_t(l)], counters);
    for (EdgePixel& e : edges) {
      if (!active[e.index]) continue;
      for (EdgeSample& sample : e.samples)
        if (sample.layer < 0 && same_surface(sample.key, layers[size_t(l)].key[e.index]))
          sample.layer = l;
    }
  }
}

// The box filter: the mean of the samples' shading. A sample on a shaded surface takes that
// shading with its own unoccluded direct light (the closed forms, no rays) times the shaded
// point's visible fraction: the visibility estimate is shared, the light's falloff and the
// surface's curvature across the pixel are not lost.
void TileRenderer::filter(const std::vector<EdgePixel>& edges, const std::vector<Layer>& layers,
                          Layer& centre) const {
  const int N = settings_.pixel_samples;
  const Layer* shaded[1 + kMaxExtraLayers] = {&centre};
  int count = 1;
  for (int l = 1; l <= kMaxExtraLayers && !layers[size_t(l)].key.empty(); ++l)
    shaded[count++] = &layers[size_t(l)];
  for (const EdgePixel& e : edges) {
    if (cancelled()) return;  // the tile is thrown away
    const size_t i = e.index;
    for (int l = 1; l < count; ++l) centre.tests[i] += shaded[l]->tests[i];
    Vec3 sum;
    float alpha = 0;
    for (const EdgeSample& sample : e.samples) {
      int l = sample.layer;
      const bool matched = l >= 0;
      if (!matched) {  // nearest shaded surface
        float best = INFINITY;
        for (int c = 0; c < count; ++c) {
          const float d = surface_distance(sample.key, shaded[c]->key[i]);
          if (d < best) best = d, l = c;
        }
        if (l < 0) l = 0;
      }
      const Layer& from = *shaded[l];
      Vec3 radiance = from.radiance[i];
      if (matched && sample.point.valid)
        radiance += sample.material.albedo * unoccluded_light(sample.point) *
                        (from.fraction[i] * float(1.0 / kPi)) -
                    from.direct[i];
      sum += radiance;
      alpha += from.alpha[i];
    }
    centre.radiance[i] = sum * (1.0f / float(N));
    centre.alpha[i] = alpha / float(N);
  }
}

void TileRenderer::antialias(int x0, int y0, int w, int h, Layer& centre,
                             TileCounters& counters) const {
  // The centre keys of the tile and of the ring of pixels around it (traced here, unshaded), so
  // that a pixel on the tile's edge compares with all its neighbours, as anywhere else.
  const std::vector<std::optional<SurfaceKey>> ring = key_ring(x0, y0, w, h, centre, counters);
  std::vector<EdgePixel> edges = edge_pixels(x0, y0, w, h, ring, counters);
  if (cancelled()) return;
  counters.supersampled_pixels += edges.size();
  if (edges.empty()) return;
  // Layers: each pixel's first sample on a surface not yet shaded, all shaded at once.
  std::vector<Layer> layers(1 + kMaxExtraLayers);
  shade_layers(x0, y0, w, h, edges, layers, counters);
  filter(edges, layers, centre);
}

Vec3 TileRenderer::escaped(Vec3 d) const {
  return scene_.background_is_sky && settings_.sky ? settings_.sky->radiance(d) : scene_.background;
}

Vec3 TileRenderer::unoccluded_light(const integrator::ShadingPoint& p) const {
  Vec3 sum = settings_.sky ? settings_.sky->irradiance(p.normal) : Vec3{};
  for (const Light& light : scene_.lights)
    sum += unoccluded_irradiance(light, p.position, p.normal);
  return sum;
}

void TileRenderer::trace_keys(const Vec3* directions, int count, TileCounters& counters,
                              SurfaceKey* keys, integrator::ShadingPoint* primary,
                              SurfaceMaterial* primary_material) const {
  for (int start = 0; start < count; start += 16) {
    const int n = std::min(16, count - start);
    backend::Ray rays[16];
    bool hit[16];
    for (int i = 0; i < n; ++i)
      rays[i] = backend::Ray{settings_.camera.position, directions[start + i], 0, INFINITY};
    trace(rays, n, primary + start, primary_material + start, hit, counters);
    // The mirrors' reflections, as shade() traces them, in a packet of their own.
    int reflecting[16], m = 0;
    for (int i = 0; i < n; ++i) {
      const integrator::ShadingPoint& p = primary[start + i];
      keys[start + i] = SurfaceKey{};
      keys[start + i].primary = key_hit(p);
      Vec3 reflected;
      if (p.valid && settings_.reflection_depth > 0 &&
          is_mirror(primary_material[start + i].index) &&
          reflect(p, directions[start + i], reflected)) {
        ++counters.reflection_rays;
        rays[m] = backend::Ray{p.shadow_origin, reflected, 0, INFINITY};
        reflecting[m++] = i;
      }
    }
    if (m == 0) continue;
    integrator::ShadingPoint seen[16];
    SurfaceMaterial seen_material[16];
    trace(rays, m, seen, seen_material, hit, counters);
    for (int j = 0; j < m; ++j) keys[start + reflecting[j]].reflected = key_hit(seen[j]);
  }
}

bool TileRenderer::trace(const backend::Ray& ray, integrator::ShadingPoint& sp,
                         SurfaceMaterial& material, TileCounters& counters) const {
  return take_hit(ray, rays_.intersect(ray, counters.estimator.queries), sp, material);
}

void TileRenderer::trace(const backend::Ray* rays, int count, integrator::ShadingPoint* sp,
                         SurfaceMaterial* material, bool* hit, TileCounters& counters) const {
  assert(count <= 16);
  std::optional<backend::SurfaceHit> hits[16];
  rays_.intersect(rays, count, hits, counters.estimator.queries);
  for (int i = 0; i < count; ++i) hit[i] = take_hit(rays[i], hits[i], sp[i], material[i]);
}

bool TileRenderer::take_hit(const backend::Ray& ray, const std::optional<backend::SurfaceHit>& hit,
                            integrator::ShadingPoint& sp, SurfaceMaterial& material) const {
  // A visible light nearer than the surface (or with none behind it) is what the ray sees.
  material.light = false;
  if (!visible_lights_.empty()) {
    float nearest = hit ? length(hit->position - ray.origin) : INFINITY;
    const Vec3 d = normalize(ray.direction);
    for (const auto& model : visible_lights_) {
      Vec3 y;
      double pdf = 0;
      if (!model->intersect(ray.origin, d, y, pdf)) continue;
      if (const float t = length(y - ray.origin); t < nearest) {
        nearest = t;
        material.light = true;
        material.emission = model->emission();
      }
    }
    if (material.light) {
      sp.valid = false;
      return false;
    }
  }
  sp.valid = bool(hit);
  if (!hit) return false;
  sp.position = hit->position;
  // Two-sided surfaces: shade the side the ray sees.
  sp.geometric_normal = dot(hit->geometric_normal, ray.direction) > 0 ? -hit->geometric_normal
                                                                      : hit->geometric_normal;
  const bool flipped = dot(hit->shading_normal, sp.geometric_normal) < 0;
  sp.normal = flipped ? -hit->shading_normal : hit->shading_normal;
  // Shadow rays start on the smooth surface the vertex normals describe, just off the facet.
  const Vec3 origin =
      settings_.terminator_offset ? hit->terminator_position[flipped ? 1 : 0] : sp.position;
  sp.shadow_origin = origin + sp.geometric_normal * rays_.origin_offset(origin);
  const bool lifted = !(origin == sp.position);
  sp.horizon_point = lifted ? sp.position : sp.shadow_origin;
  sp.horizon_normal = lifted ? sp.normal : sp.geometric_normal;
  sp.mesh = hit->mesh;
  const Material& m = scene_.materials[hit->material];
  Vec3 base = m.albedo * hit->color;
  if (m.albedo_map) base = base * m.albedo_map->lookup(hit->texcoord);
  // An emitter is seen from the side it emits to: the one its triangles wind round.
  const bool front = dot(hit->geometric_normal, ray.direction) < 0;
  material = {hit->material, m.diffuse(base), front ? m.emission : Vec3{}};
  sp.specular_f0 = m.glossy() ? m.f0(base) : Vec3{};
  sp.roughness = m.roughness;
  sp.to_viewer = -ray.direction;
  return true;
}

bool TileRenderer::reflect(const integrator::ShadingPoint& p, Vec3 d, Vec3& reflected) const {
  reflected = normalize(d - p.normal * (2 * dot(d, p.normal)));
  return dot(reflected, p.geometric_normal) > 0;  // else the shading normal bent too far
}

bool TileRenderer::is_mirror(uint32_t material) const {
  return max_component(scene_.materials[material].mirror) > 0;
}

}  // namespace penumbra::renderer
