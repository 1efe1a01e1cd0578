#include "frame_plan.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <tuple>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "vxp/runtime/level_streamer.h"
#include "vxp/runtime/mesh_object.h"
#include "vxp/runtime/voxel_object.h"

namespace vxp {

namespace {

// How far a proxy may reach beyond its instance's grid box, in radii of the grid's bounding sphere: it encloses the
// voxels with a margin of a few proxy cells (enclosing_proxy.h), well inside a quarter radius.
constexpr double kProxyReach = 1.25;

// The pixels [x0, y0) .. [x1, y1) that the box [-1,1]^3 of the object can cover: the bounding rectangle of
// its projected corners, a pixel wider, or the whole viewport when the box reaches behind the eye.
glm::ivec4 screen_rect(const ObjectMatrices& m, int width, int height) {
  const glm::mat4 mvp = m.projection * m.model_view;
  glm::vec2 lo(INFINITY), hi(-INFINITY);
  for (int i = 0; i < 8; ++i) {
    const glm::vec4 c = mvp * glm::vec4(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1, 1);
    if (c.w <= 0) return {0, 0, width, height};
    lo = glm::min(lo, glm::vec2(c) / c.w);
    hi = glm::max(hi, glm::vec2(c) / c.w);
  }
  const glm::vec2 size(width, height);
  const glm::vec2 p0 = glm::floor((lo * 0.5f + 0.5f) * size) - 1.0f, p1 = glm::ceil((hi * 0.5f + 0.5f) * size) + 1.0f;
  const glm::ivec2 a = glm::clamp(glm::ivec2(p0), glm::ivec2(0), glm::ivec2(width, height));
  const glm::ivec2 b = glm::clamp(glm::ivec2(p1), a, glm::ivec2(width, height));
  return {a.x, a.y, b.x, b.y};
}

// True when the box [-1,1]^3 of the object lies wholly outside one plane of the view frustum.
bool outside_frustum(const ObjectMatrices& m) {
  const glm::mat4 mvp = m.projection * m.model_view;
  int outside[6] = {};
  for (int i = 0; i < 8; ++i) {
    const glm::vec4 c = mvp * glm::vec4(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1, 1);
    for (int axis = 0; axis < 3; ++axis) {
      outside[2 * axis] += c[axis] < -c.w;
      outside[2 * axis + 1] += c[axis] > c.w;
    }
  }
  return std::any_of(std::begin(outside), std::end(outside), [](int n) { return n == 8; });
}

// For streaming (LevelStreamer::PageReach): where a box of normalized object space lies for the view. It is in
// view unless it lies wholly outside a side of the view frustum or before its near plane, where no pixel's ray
// reaches it (the far plane is not tested: the depth range encloses the scene), and near the view within a
// frustum kAhead wider on each side.
LevelStreamer::PageView box_view(const glm::dmat4& mvp, const glm::dvec3& lo, const glm::dvec3& hi) {
  constexpr double kAhead = 0.5;  // of the view's half-width: a turn of about a third of the field of view
  int outside[5] = {}, far_outside[4] = {};
  double nearest = std::numeric_limits<double>::max();
  for (int i = 0; i < 8; ++i) {
    const glm::dvec4 c = mvp * glm::dvec4(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z, 1);
    const double wide = (1 + kAhead) * c.w;
    outside[0] += c.x < -c.w, far_outside[0] += c.x < -wide;
    outside[1] += c.x > c.w, far_outside[1] += c.x > wide;
    outside[2] += c.y < -c.w, far_outside[2] += c.y < -wide;
    outside[3] += c.y > c.w, far_outside[3] += c.y > wide;
    outside[4] += c.z > c.w;  // reversed Z: nearer than the near plane
    nearest = std::min(nearest, c.w);
  }
  const auto any_all = [](const int* n, int count) { return std::any_of(n, n + count, [](int k) { return k == 8; }); };
  LevelStreamer::PageView view;
  view.in_view = !any_all(outside, 5);
  view.near_view = !any_all(far_outside, 4) && outside[4] != 8;
  view.depth = std::max(nearest, 0.0);
  return view;
}

// The drawn instances, nearest first, with their matrices, levels and rectangles; counts the culled and skipped.
std::vector<PlannedInstance> drawn_instances(const Scene& scene, const Camera& camera, const RenderSettings& settings,
                                             LevelStreamer* streamer, FramePlan& plan) {
  const double aspect = double(settings.width) / settings.height;
  const double pixels_per_tan = settings.height / (2 * std::tan(glm::radians(camera.fov_y_degrees) / 2));
  std::vector<PlannedInstance> drawn;
  for (const VoxelInstance& instance : scene.voxels) {
    PlannedInstance p;
    p.instance = &instance;
    p.m = object_matrices(camera, plan.depth, aspect, instance.model());
    if (outside_frustum(p.m)) {
      ++plan.instances_culled;
      continue;
    }
    const Sphere source = instance.source_bounds(), grid = instance.grid_bounds();
    const double to_source = glm::length(source.centre - camera.eye);
    if (settings.skip_below_pixels > 0 && to_source > source.radius &&
        2 * source.radius / to_source * pixels_per_tan < settings.skip_below_pixels) {
      ++plan.instances_skipped;
      continue;
    }
    const double to_grid = glm::length(grid.centre - camera.eye);
    p.distance = std::max(to_grid - grid.radius, 0.0);
    p.back_faces = to_grid - kProxyReach * grid.radius <= plan.depth.near_plane;
    p.mirrored = glm::determinant(glm::dmat3(instance.model())) < 0;
    p.level = choose_level(instance, camera, settings);
    if (streamer) {
      const glm::dmat4 mvp = glm::dmat4(p.m.projection) * glm::dmat4(p.m.model_view);
      p.level = streamer->level_for(*instance.object, p.level, p.distance,
                                    [&](const glm::dvec3& lo, const glm::dvec3& hi) { return box_view(mvp, lo, hi); });
    }
    p.rect = screen_rect(p.m, settings.width, settings.height);
    if (settings.mode == RenderMode::ssbvb && settings.box_proxy_pixels_per_triangle > 0) {
      const double pixels = double(p.rect.z - p.rect.x) * (p.rect.w - p.rect.y);
      p.box_proxy = pixels < settings.box_proxy_pixels_per_triangle *
                                 instance.object->proxy_triangle_count(p.level, settings.per_level_proxy);
      plan.instances_box_proxy += p.box_proxy;
    }
    drawn.push_back(p);
  }
  std::stable_sort(drawn.begin(), drawn.end(),
                   [](const PlannedInstance& a, const PlannedInstance& b) { return a.distance < b.distance; });
  return drawn;
}

// Each instance's package, ranked by first appearance: batches sort by it, and the order must not depend on the
// packages' addresses.
std::vector<std::uint32_t> package_ranks(const std::vector<PlannedInstance>& instances) {
  std::vector<const VoxelObject*> objects;
  std::vector<std::uint32_t> rank(instances.size());
  for (std::size_t i = 0; i < instances.size(); ++i) {
    auto it = std::find(objects.begin(), objects.end(), instances[i].instance->object);
    rank[i] = static_cast<std::uint32_t>(it - objects.begin());
    if (it == objects.end()) objects.push_back(instances[i].instance->object);
  }
  return rank;
}

// The indices 0 .. count-1 in ascending order of key(i) (a key that ends with i orders ties as they came).
template <typename Key>
std::vector<std::uint32_t> order_by(std::uint32_t count, Key key) {
  std::vector<std::uint32_t> index(count);
  for (std::uint32_t i = 0; i < count; ++i) index[i] = i;
  std::sort(index.begin(), index.end(), [&](std::uint32_t a, std::uint32_t b) { return key(a) < key(b); });
  return index;
}

// The end of the run of entries from `begin` on (before `end`) that `same` says belong with entry `begin`.
template <typename Same>
std::uint32_t run_end(std::uint32_t begin, std::uint32_t end, Same same) {
  std::uint32_t k = begin;
  while (k < end && same(k)) ++k;
  return k;
}

bool same_package_and_level(const PlannedInstance& a, const PlannedInstance& b) {
  return a.instance->object == b.instance->object && a.level == b.level;
}

// The ssbvb layers: layers, groups (package and level) inside them, pre-pass draws, filter tiles, filled-list
// parts and appended-point bits.
void plan_ssbvb_layers(const RenderSettings& settings, FramePlan& plan, const std::vector<std::uint32_t>& layer_of) {
  std::vector<std::uint8_t> tile_seen(std::size_t((settings.width + 7) / 8) * ((settings.height + 7) / 8), 0);
  std::vector<glm::ivec4> group_rects;
  const auto& order = plan.instances;
  const auto count = static_cast<std::uint32_t>(order.size());
  std::uint32_t draws = 0;
  std::vector<std::pair<const VoxelObject*, std::uint32_t>> tables;  // (package, level) drawn so far
  for (std::uint32_t k = 0; k < count;) {
    PlannedLayer layer;
    layer.instances.begin = k;
    const std::uint32_t end = run_end(k, count, [&](std::uint32_t j) { return layer_of[j] == layer_of[k]; });
    std::uint64_t filled_base = 0;
    for (std::uint32_t g = k; g < end;) {
      PlannedGroup group;
      group.instances = {g,
                         run_end(g, end, [&](std::uint32_t j) { return same_package_and_level(order[j], order[g]); })};
      group.tile_base = static_cast<std::uint32_t>(plan.tiles.size());
      group_rects.clear();
      std::uint64_t area = 0;
      const std::uint64_t points = order[g].instance->object->point_count(order[g].level);
      for (std::uint32_t j = group.instances.begin; j < group.instances.end; ++j) {
        const glm::ivec4& r = order[j].rect;
        group_rects.push_back(r);
        area += std::uint64_t(r.z - r.x) * (r.w - r.y);
        if (settings.draw_filled_slots_only && layer.appended_bits + points <= kMaxAppendedBits) {
          plan.instances[j].appended_bit = static_cast<std::uint32_t>(layer.appended_bits);
          layer.appended_bits += points;
        }
      }
      append_rect_tiles(group_rects.data(), group_rects.size(), settings.width, settings.height, 8, tile_seen,
                        plan.tiles);
      group.tile_count = static_cast<std::uint32_t>(plan.tiles.size()) - group.tile_base;
      // The group's filled entries are at most its rectangles' pixels, and the rectangles of a layer are
      // disjoint: the parts fit the W x H list one after the other.
      group.filled_base = static_cast<std::uint32_t>(filled_base);
      group.draw = draws++;
      const std::pair<const VoxelObject*, std::uint32_t> table{order[g].instance->object, order[g].level};
      group.first_of_table = std::find(tables.begin(), tables.end(), table) == tables.end();
      if (group.first_of_table) tables.push_back(table);
      filled_base += area;
      layer.groups.push_back(group);
      g = group.instances.end;
    }
    // A pre-pass draw per run of one package, level, face setting and proxy (each level draws its own proxy,
    // VoxelObject::proxy).
    for (std::uint32_t d = k; d < end;) {
      const PlannedInstance& first = order[d];
      const std::uint32_t e = run_end(d, end, [&](std::uint32_t j) {
        return order[j].instance->object == first.instance->object && order[j].level == first.level &&
               order[j].mirrored == first.mirrored && order[j].back_faces == first.back_faces &&
               order[j].box_proxy == first.box_proxy;
      });
      layer.prepass_draws.push_back({d, e});
      d = e;
    }
    layer.instances.end = end;
    plan.layers.push_back(std::move(layer));
    k = end;
  }
}

}  // namespace

std::uint32_t choose_level(const VoxelInstance& instance, const Camera& camera, const RenderSettings& settings) {
  const VoxelObject& object = *instance.object;
  if (settings.lod >= 0) return object.stored_level(static_cast<std::uint32_t>(settings.lod), true);
  const Sphere bounds = instance.source_bounds();
  const double nearest = std::max(glm::length(bounds.centre - camera.eye) - bounds.radius, bounds.radius * 1e-3);
  const double pixel = 2 * nearest * std::tan(glm::radians(camera.fov_y_degrees) / 2) / settings.height;
  // cell(l) = cell(0) / 2^l <= pixel  <=>  l >= log2(cell(0) / pixel)
  const double wanted = std::ceil(std::log2(instance.cell_size_world(0) / pixel));
  const double finest = object.levels().back();
  return object.stored_level(static_cast<std::uint32_t>(std::clamp(wanted, 0.0, finest)), false);
}

FramePlan plan_frame(const Scene& scene, const Camera& camera, const RenderSettings& settings,
                     LevelStreamer* streamer) {
  FramePlan plan;
  plan.proxy_reach_cells = settings.per_level_proxy ? 0.25 : 2.0;
  const double aspect = double(settings.width) / settings.height;
  // One depth range for the whole scene, so voxels and triangles share one depth buffer.
  std::optional<Sphere> bounds;
  auto include = [&](const Sphere& s) { bounds = bounds ? enclose(*bounds, s) : s; };
  // The depth range encloses every proxy, so that only an eye near or inside one makes its back faces count.
  for (const VoxelInstance& v : scene.voxels) {
    const Sphere grid = v.grid_bounds();
    include({grid.centre, kProxyReach * grid.radius});
  }
  for (const MeshObject* m : scene.meshes) include(m->bounds());
  plan.depth = depth_range_for(camera, bounds.value_or(Sphere{}));
  plan.view = object_matrices(camera, plan.depth, aspect, glm::dmat4(1));
  plan.view.view_to_object = glm::mat3(1.0f);
  plan.view.camera_object = glm::vec3(0.0f);
  plan.camera_fov_y = camera.fov_y_degrees;
  if (settings.mode == RenderMode::mesh) return plan;

  const std::vector<PlannedInstance> nearest_first = drawn_instances(scene, camera, settings, streamer, plan);
  for (const PlannedInstance& p : nearest_first) ++plan.instances_per_level[p.level];
  if (!nearest_first.empty()) plan.nearest_level = static_cast<int>(nearest_first.front().level);
  const auto count = static_cast<std::uint32_t>(nearest_first.size());
  if (count == 0) return plan;
  const std::vector<std::uint32_t> rank = package_ranks(nearest_first);

  // The drawing order. Points: by package and level, nearest first inside those (one instanced draw per package
  // and level), or nearest first without batching. ssbvb and raytrace: by layer of non-overlapping rectangles
  // where the ssbvb passes are batched (else one instance a layer, nearest first), then package, level and face
  // setting, nearest first inside those.
  const bool batched_points = settings.mode == RenderMode::points && settings.batch_instances;
  const bool batched_layers =
      settings.mode == RenderMode::ssbvb && settings.batch_instances && settings.draw_filled_slots_only;
  std::vector<std::uint32_t> layers(count);
  if (batched_layers) {
    std::vector<glm::ivec4> rects(count);
    for (std::uint32_t i = 0; i < count; ++i) rects[i] = nearest_first[i].rect;
    layers = overlap_layers(rects, settings.width, settings.height);
  } else {
    for (std::uint32_t i = 0; i < count; ++i) layers[i] = i;
  }
  std::vector<std::uint32_t> index;
  if (batched_points)
    index = order_by(count, [&](std::uint32_t i) { return std::make_tuple(rank[i], nearest_first[i].level, i); });
  else
    index = order_by(count, [&](std::uint32_t i) {
      const PlannedInstance& p = nearest_first[i];
      return std::make_tuple(layers[i], rank[i], p.level, p.mirrored, p.back_faces, p.box_proxy, i);
    });
  std::vector<std::uint32_t> table_layer(count);
  plan.instances.resize(count);
  for (std::uint32_t k = 0; k < count; ++k) {
    plan.instances[k] = nearest_first[index[k]];
    table_layer[k] = layers[index[k]];
    if (index[k] == 0) plan.nearest = k;
  }

  if (settings.mode == RenderMode::ssbvb) {
    plan_ssbvb_layers(settings, plan, table_layer);
  } else if (settings.mode == RenderMode::points) {
    // One layer: a group per package and level, or per instance without batching.
    PlannedLayer layer;
    layer.instances = {0, count};
    for (std::uint32_t g = 0; g < count;) {
      const std::uint32_t e =
          batched_points
              ? run_end(g, count,
                        [&](std::uint32_t j) { return same_package_and_level(plan.instances[j], plan.instances[g]); })
              : g + 1;
      layer.groups.push_back({{g, e}});
      g = e;
    }
    plan.layers.push_back(std::move(layer));
  } else {
    for (std::uint32_t k = 0; k < count; ++k) {
      PlannedLayer layer;
      layer.instances = {k, k + 1};
      layer.groups.push_back({{k, k + 1}});
      plan.layers.push_back(std::move(layer));
    }
  }
  return plan;
}

namespace {
bool overlap(const glm::ivec4& a, const glm::ivec4& b) { return a.x < b.z && b.x < a.z && a.y < b.w && b.y < a.w; }
bool empty(const glm::ivec4& r) { return r.z <= r.x || r.w <= r.y; }
}  // namespace

std::vector<std::uint32_t> overlap_layers(const std::vector<glm::ivec4>& rects, int width, int height) {
  // Rectangles are filed in every 64-pixel bin they touch; a new one is tested exactly against those filed in its
  // bins (a rectangle filed in several of them is tested more than once, which max() does not mind).
  constexpr int kBin = 64;
  const int bins_x = std::max((width + kBin - 1) / kBin, 1), bins_y = std::max((height + kBin - 1) / kBin, 1);
  std::vector<std::vector<std::uint32_t>> bins(std::size_t(bins_x) * bins_y);
  std::vector<std::uint32_t> layers(rects.size(), 0);
  for (std::size_t i = 0; i < rects.size(); ++i) {
    const glm::ivec4& r = rects[i];
    if (empty(r)) continue;
    const int bx0 = std::clamp(r.x / kBin, 0, bins_x - 1), bx1 = std::clamp((r.z - 1) / kBin, 0, bins_x - 1);
    const int by0 = std::clamp(r.y / kBin, 0, bins_y - 1), by1 = std::clamp((r.w - 1) / kBin, 0, bins_y - 1);
    std::uint32_t layer = 0;
    for (int by = by0; by <= by1; ++by)
      for (int bx = bx0; bx <= bx1; ++bx)
        for (std::uint32_t j : bins[std::size_t(by) * bins_x + bx])
          if (layers[j] + 1 > layer && overlap(rects[j], r)) layer = layers[j] + 1;
    layers[i] = layer;
    for (int by = by0; by <= by1; ++by)
      for (int bx = bx0; bx <= bx1; ++bx) bins[std::size_t(by) * bins_x + bx].push_back(static_cast<std::uint32_t>(i));
  }
  return layers;
}

void append_rect_tiles(const glm::ivec4* rects, std::size_t count, int width, int height, int tile,
                       std::vector<std::uint8_t>& seen, std::vector<glm::uvec2>& tiles) {
  const int tiles_x = (width + tile - 1) / tile, tiles_y = (height + tile - 1) / tile;
  const std::size_t first = tiles.size();
  for (std::size_t i = 0; i < count; ++i) {
    const glm::ivec4& r = rects[i];
    if (empty(r)) continue;
    const int tx1 = std::min((r.z - 1) / tile, tiles_x - 1), ty1 = std::min((r.w - 1) / tile, tiles_y - 1);
    for (int ty = std::max(r.y / tile, 0); ty <= ty1; ++ty)
      for (int tx = std::max(r.x / tile, 0); tx <= tx1; ++tx) {
        std::uint8_t& s = seen[std::size_t(ty) * tiles_x + tx];
        if (!s) {
          s = 1;
          tiles.emplace_back(tx, ty);
        }
      }
  }
  for (std::size_t i = first; i < tiles.size(); ++i) seen[std::size_t(tiles[i].y) * tiles_x + tiles[i].x] = 0;
}

}  // namespace vxp
