// Conservative surface voxelization: triangles binned into 64^3 tiles, each tile voxelized by one thread with
// the separating axis test, attributes accumulated from the clipped triangle parts; see voxelize.h.
#include "tools/voxelize/voxelize.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

#include <glm/vec2.hpp>

#include "tools/common/progress.h"
#include "tools/voxelize/triangle_box.h"
#include "vxp/formats/error.h"

namespace vxp {
namespace {

using namespace voxelize_detail;

constexpr std::uint32_t kMaxLevel = 16;
constexpr int kTileBits = 6;

bool finite(const std::array<double, 3>& p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

// A triangle in voxel coordinates, with its closed-cell voxel range (clamped to the grid).
struct PreparedTriangle {
  glm::dvec3 v[3];
  glm::dvec3 unit_normal;
  glm::ivec3 lo, hi;
  std::uint32_t source;  // index in the soup
};

// Everything one voxel accumulates from the triangle parts inside its cell.
struct Accumulator {
  glm::dvec3 normal_area;  // sum of area * unit normal
  glm::dvec3 normal_sum;   // sum of unit normals (for cells touched with zero area)
  double area;
  glm::dvec3 color_area;  // sum of area * linear colour
  glm::dvec3 color_sum;
  std::uint32_t parts;
  double best_area;  // largest part so far (-1: none)
  glm::vec3 best_normal;
  glm::vec2 best_uv;
  std::int32_t material;
};

struct Scratch {
  std::vector<Accumulator> cells;
  std::vector<std::uint8_t> used;
  std::vector<std::uint32_t> touched;
};

// Which attributes are the same on every voxel: those grids keep the value as background, with no voxels.
struct Uniformity {
  bool uv = false, albedo = false, material = false;
  openvdb::Vec3f albedo_value{1.0f};
  std::int32_t material_value = 0;
};

Uniformity uniformity_of(const TriangleSoup& soup) {
  Uniformity u;
  u.uv = !soup.has_uvs();
  std::vector<bool> used(soup.materials.size(), false);
  for (const std::int32_t m : soup.material)
    if (m >= 0 && static_cast<std::size_t>(m) < used.size()) used[m] = true;
  if (soup.material.empty() && !used.empty()) used[0] = true;
  int first = -1;
  u.material = u.albedo = true;
  for (std::size_t m = 0; m < used.size(); ++m) {
    if (!used[m]) continue;
    const Material& material = soup.materials[m];
    if (material.texture >= 0) u.albedo = false;
    if (first < 0) {
      first = static_cast<int>(m);
      u.material_value = first;
      u.albedo_value =
          openvdb::Vec3f(material.base_color_factor[0], material.base_color_factor[1], material.base_color_factor[2]);
    } else {
      u.material = false;
      if (material.base_color_factor != soup.materials[first].base_color_factor) u.albedo = false;
    }
  }
  return u;
}

using MaskLeaf = openvdb::MaskGrid::TreeType::LeafNodeType;
using Vec3Leaf = openvdb::Vec3SGrid::TreeType::LeafNodeType;
using Int32Leaf = openvdb::Int32Grid::TreeType::LeafNodeType;

// The leaves of one tile, built without touching the shared trees, then handed over under a lock.
struct TileLeaves {
  std::vector<std::unique_ptr<MaskLeaf>> surface;
  std::vector<std::unique_ptr<Vec3Leaf>> normal, uv, albedo;
  std::vector<std::unique_ptr<Int32Leaf>> material;
};

}  // namespace

GridTransform padded_bounding_grid(const TriangleSoup& soup, std::uint32_t level, const std::string& source) {
  if (level < 1 || level > kMaxLevel)
    throw Error(ErrorKind::usage,
                "--level " + std::to_string(level) + " is out of range (1 to " + std::to_string(kMaxLevel) + ")");
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  for (std::size_t t = 0; t < soup.triangle_count(); ++t) {
    const auto* c = &soup.corners[3 * t];
    if (!finite(c[0]) || !finite(c[1]) || !finite(c[2])) continue;
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], c[k][a]);
        hi[a] = std::max(hi[a], c[k][a]);
      }
  }
  if (!(lo.x <= hi.x)) throw_bad_input(source, "", "no triangle has finite coordinates");
  const double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  if (!(extent > 0) || !std::isfinite(extent))
    throw_bad_input(source, "", "the mesh has zero extent (all corners coincide)");
  const double cells = std::ldexp(1.0, static_cast<int>(level));
  GridTransform grid;
  grid.finest_level = level;
  // 1.25 voxels of padding on each side of the longest axis: the mesh's extremes sit inside a cell, never on a
  // cell boundary, where the last rounding bit of a translated or scaled copy would decide the border layer.
  grid.voxel_size = extent / (level >= 2 ? cells - 2.5 : 1.0);
  for (int a = 0; a < 3; ++a) grid.origin[a] = 0.5 * (lo[a] + hi[a]) - 0.5 * cells * grid.voxel_size;
  return grid;
}

VoxelGridSet voxelize(const TriangleSoup& soup, const VoxelizeOptions& options, const std::string& source,
                      VoxelizeStats* stats_out) {
  openvdb::initialize();
  VoxelizeStats stats;
  stats.triangles = soup.triangle_count();
  const GridTransform grid = options.grid ? *options.grid : padded_bounding_grid(soup, options.level, source);
  const std::uint32_t level = grid.finest_level;
  if (level < 1 || level > kMaxLevel)
    throw Error(ErrorKind::usage, "level " + std::to_string(level) + " is out of range");
  if (options.solid && level > static_cast<std::uint32_t>(kMaxSolidLevel))
    throw Error(ErrorKind::usage, "--solid works up to level " + std::to_string(kMaxSolidLevel));
  const int cells = 1 << level;
  const glm::dvec3 origin(grid.origin[0], grid.origin[1], grid.origin[2]);
  const double inv_size = 1.0 / grid.voxel_size;

  // 1. Triangles in voxel coordinates; non-finite and zero-area ones skipped and counted.
  std::vector<PreparedTriangle> triangles;
  triangles.reserve(soup.triangle_count());
  glm::dvec3 bmin(INFINITY), bmax(-INFINITY);
  for (std::size_t t = 0; t < soup.triangle_count(); ++t) {
    const auto* c = &soup.corners[3 * t];
    if (!finite(c[0]) || !finite(c[1]) || !finite(c[2])) {
      ++stats.skipped_non_finite;
      continue;
    }
    PreparedTriangle p;
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 object(c[k][0], c[k][1], c[k][2]);
      bmin = glm::min(bmin, object);
      bmax = glm::max(bmax, object);
      p.v[k] = (object - origin) * inv_size;
    }
    const glm::dvec3 n = glm::cross(p.v[1] - p.v[0], p.v[2] - p.v[0]);
    const double length = glm::length(n);
    if (!(length > 0)) {
      ++stats.skipped_degenerate;
      continue;
    }
    p.unit_normal = n / length;
    const glm::dvec3 lo = glm::min(p.v[0], glm::min(p.v[1], p.v[2]));
    const glm::dvec3 hi = glm::max(p.v[0], glm::max(p.v[1], p.v[2]));
    bool outside = false;
    for (int a = 0; a < 3; ++a) {
      // Closed cell i = [i, i+1] meets [lo, hi] iff ceil(lo) - 1 <= i <= floor(hi).
      const double first = std::ceil(lo[a]) - 1, last = std::floor(hi[a]);
      if (last < 0 || first > cells - 1) outside = true;
      p.lo[a] = static_cast<int>(std::clamp(first, 0.0, cells - 1.0));
      p.hi[a] = static_cast<int>(std::clamp(last, 0.0, cells - 1.0));
    }
    if (outside) continue;  // wholly outside an explicit grid
    p.source = static_cast<std::uint32_t>(t);
    triangles.push_back(p);
  }
  if (triangles.empty())
    throw_bad_input(source, "", "no triangle with finite coordinates and non-zero area to voxelize");

  // 2. Bin triangles into the tiles whose closed box they meet: (tile << 32 | triangle) keys, sorted.
  const int tile_bits = std::min<int>(kTileBits, static_cast<int>(level));
  const int tile = 1 << tile_bits;
  const int tiles_per_axis = cells / tile;
  auto tiles_of = [&](const PreparedTriangle& p, auto&& emit) {
    const glm::ivec3 tlo = p.lo >> tile_bits, thi = p.hi >> tile_bits;
    if (tlo == thi) {
      emit(tlo);
      return;
    }
    const TriangleAxes axes(p.v[0], p.v[1], p.v[2]);
    const double half = 0.5 * tile * (1 + 1e-9);
    for (int z = tlo.z; z <= thi.z; ++z)
      for (int y = tlo.y; y <= thi.y; ++y)
        for (int x = tlo.x; x <= thi.x; ++x)
          if (axes.overlaps(glm::dvec3(x + 0.5, y + 0.5, z + 0.5) * static_cast<double>(tile), half))
            emit(glm::ivec3(x, y, z));
  };
  auto tile_key = [&](const glm::ivec3& t) {
    return (static_cast<std::uint64_t>(t.z) * tiles_per_axis + t.y) * tiles_per_axis + t.x;
  };
  std::vector<std::uint64_t> offsets(triangles.size() + 1, 0);
  tbb::parallel_for(std::size_t(0), triangles.size(), [&](std::size_t i) {
    std::uint64_t n = 0;
    tiles_of(triangles[i], [&](const glm::ivec3&) { ++n; });
    offsets[i + 1] = n;
  });
  for (std::size_t i = 0; i < triangles.size(); ++i) offsets[i + 1] += offsets[i];
  std::vector<std::uint64_t> pairs(offsets.back());
  tbb::parallel_for(std::size_t(0), triangles.size(), [&](std::size_t i) {
    std::uint64_t at = offsets[i];
    tiles_of(triangles[i], [&](const glm::ivec3& t) { pairs[at++] = tile_key(t) << 32 | i; });
  });
  std::vector<std::uint64_t>().swap(offsets);
  tbb::parallel_sort(pairs.begin(), pairs.end());
  stats.triangle_tile_pairs = pairs.size();
  std::vector<std::size_t> tile_starts;
  for (std::size_t i = 0; i < pairs.size(); ++i)
    if (i == 0 || (pairs[i] >> 32) != (pairs[i - 1] >> 32)) tile_starts.push_back(i);
  tile_starts.push_back(pairs.size());

  // 3. Voxelize the tiles in parallel; each tile's voxels go into small trees merged into the output.
  const Uniformity uniform = uniformity_of(soup);
  VoxelGridSet result;
  result.surface = openvdb::MaskGrid::create(false);
  result.normal = openvdb::Vec3SGrid::create(openvdb::Vec3f(0.0f));
  result.uv = openvdb::Vec3SGrid::create(openvdb::Vec3f(0.0f));
  result.albedo = openvdb::Vec3SGrid::create(uniform.albedo ? uniform.albedo_value : openvdb::Vec3f(0.0f));
  result.material = openvdb::Int32Grid::create(uniform.material ? uniform.material_value : -1);
  if (uniform.uv) result.uv->insertMeta("vxp_uniform", openvdb::BoolMetadata(true));
  if (uniform.albedo) result.albedo->insertMeta("vxp_uniform", openvdb::BoolMetadata(true));
  if (uniform.material) result.material->insertMeta("vxp_uniform", openvdb::BoolMetadata(true));
  std::mutex merge_mutex;
  std::atomic<std::uint64_t> pairs_done{0}, thin_sheets{0};
  const std::size_t tile_cells = static_cast<std::size_t>(tile) * tile * tile;
  tbb::enumerable_thread_specific<Scratch> scratch_per_thread([&] {
    Scratch s;
    s.cells.resize(tile_cells);
    s.used.assign(tile_cells, 0);
    return s;
  });
  const bool has_uvs = soup.has_uvs();

  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, tile_starts.size() - 1, 1), [&](const tbb::blocked_range<std::size_t>& range) {
        Scratch& scratch = scratch_per_thread.local();
        for (std::size_t g = range.begin(); g != range.end(); ++g) {
          const std::uint64_t key = pairs[tile_starts[g]] >> 32;
          const glm::ivec3 tile_coord(static_cast<int>(key % tiles_per_axis),
                                      static_cast<int>(key / tiles_per_axis % tiles_per_axis),
                                      static_cast<int>(key / tiles_per_axis / tiles_per_axis));
          const glm::ivec3 tile_lo = tile_coord * tile;
          const glm::ivec3 tile_hi = tile_lo + (tile - 1);

          for (std::size_t pi = tile_starts[g]; pi < tile_starts[g + 1]; ++pi) {
            const PreparedTriangle& p = triangles[pairs[pi] & 0xffffffffu];
            const glm::ivec3 lo = glm::max(p.lo, tile_lo), hi = glm::min(p.hi, tile_hi);
            const TriangleAxes axes(p.v[0], p.v[1], p.v[2]);
            const glm::dvec3 e1 = p.v[1] - p.v[0], e2 = p.v[2] - p.v[0];
            const double d00 = glm::dot(e1, e1), d01 = glm::dot(e1, e2), d11 = glm::dot(e2, e2);
            const double inv_denominator = 1.0 / (d00 * d11 - d01 * d01);
            const std::int32_t material_id = soup.material.empty() ? 0 : soup.material[p.source];
            const Material& material = soup.materials[std::clamp<std::int32_t>(
                material_id, 0, static_cast<std::int32_t>(soup.materials.size()) - 1)];
            const Texture* texture = material.texture >= 0 ? &soup.textures[material.texture] : nullptr;
            glm::vec2 uv[3] = {glm::vec2(0.0f), glm::vec2(0.0f), glm::vec2(0.0f)};
            if (has_uvs)
              for (int k = 0; k < 3; ++k) uv[k] = {soup.uvs[3 * p.source + k][0], soup.uvs[3 * p.source + k][1]};

            // Walk columns along the normal's dominant axis w; the plane bounds the cells of each column.
            const glm::dvec3& n = p.unit_normal;
            const int w = std::abs(n.x) >= std::abs(n.y) ? (std::abs(n.x) >= std::abs(n.z) ? 0 : 2)
                                                         : (std::abs(n.y) >= std::abs(n.z) ? 1 : 2);
            const int u = (w + 1) % 3, v = (w + 2) % 3;
            const double plane = glm::dot(n, p.v[0]);
            // Found in hardening (issue 8): the unit normal of a sliver or needle is only as accurate as its short
            // edge, so its corners can lie well off the plane computed from it (1e-3 voxels and more), and cells
            // the triangle meets fell outside [wmin, wmax]: holes. Widen the column range by the corners' distance
            // from that plane along w (about 1e-16 voxels for a well-shaped triangle).
            double off_plane = 0;
            for (int k = 1; k < 3; ++k) off_plane = std::max(off_plane, std::abs(glm::dot(n, p.v[k]) - plane));
            const double margin = 1e-6 + off_plane / std::abs(n[w]);
            for (int a = lo[u]; a <= hi[u]; ++a) {
              for (int b = lo[v]; b <= hi[v]; ++b) {
                double wmin = INFINITY, wmax = -INFINITY;
                for (int corner = 0; corner < 4; ++corner) {
                  const double xu = a + (corner & 1), xv = b + (corner >> 1);
                  const double xw = (plane - n[u] * xu - n[v] * xv) / n[w];
                  wmin = std::min(wmin, xw);
                  wmax = std::max(wmax, xw);
                }
                // Closed cell c meets [wmin, wmax] iff ceil(wmin) - 1 <= c <= floor(wmax); a margin of 1e-6 voxels
                // covers the rounding of wmin/wmax (the separating axis test below decides exactly).
                const int first = static_cast<int>(std::max<double>(lo[w], std::ceil(wmin - margin) - 1));
                const int last = static_cast<int>(std::min<double>(hi[w], std::floor(wmax + margin)));
                for (int c = first; c <= last; ++c) {
                  glm::ivec3 voxel;
                  voxel[u] = a;
                  voxel[v] = b;
                  voxel[w] = c;
                  const glm::dvec3 corner(voxel);
                  if (!axes.overlaps(corner + 0.5, 0.5)) continue;

                  const Polygon part = clip_to_unit_box(p.v[0] - corner, p.v[1] - corner, p.v[2] - corner);
                  double area;
                  glm::dvec3 centroid;
                  area_and_centroid(part, n, area, centroid);
                  if (part.n == 0) centroid = glm::clamp(p.v[0] - corner, 0.0, 1.0);  // touch decided by SAT alone
                  centroid += corner;
                  const glm::dvec3 d = centroid - p.v[0];
                  const double d20 = glm::dot(d, e1), d21 = glm::dot(d, e2);
                  const double bv = (d11 * d20 - d01 * d21) * inv_denominator;
                  const double bw = (d00 * d21 - d01 * d20) * inv_denominator;
                  const double bu = 1.0 - bv - bw;
                  const glm::vec2 part_uv =
                      static_cast<float>(bu) * uv[0] + static_cast<float>(bv) * uv[1] + static_cast<float>(bw) * uv[2];
                  glm::dvec3 color(material.base_color_factor[0], material.base_color_factor[1],
                                   material.base_color_factor[2]);
                  if (texture) {
                    const auto sample =
                        texture->sample_bilinear(part_uv.x, part_uv.y, material.wrap_s, material.wrap_t);
                    color *= glm::dvec3(sample[0], sample[1], sample[2]);
                  }

                  const glm::ivec3 local = voxel - tile_lo;
                  const std::uint32_t index = (static_cast<std::uint32_t>(local.z) * tile + local.y) * tile + local.x;
                  Accumulator& acc = scratch.cells[index];
                  if (!scratch.used[index]) {
                    scratch.used[index] = 1;
                    scratch.touched.push_back(index);
                    acc = Accumulator{};
                    acc.best_area = -1;
                  }
                  acc.normal_area += area * n;
                  acc.normal_sum += n;
                  acc.area += area;
                  acc.color_area += area * color;
                  acc.color_sum += color;
                  ++acc.parts;
                  if (area > acc.best_area) {
                    acc.best_area = area;
                    acc.best_normal = glm::vec3(n);
                    acc.best_uv = part_uv;
                    acc.material = material_id;
                  }
                }
              }
            }
          }

          // Finish the tile's voxels (in index order) into leaves of their own, then hand those to the output trees.
          std::sort(scratch.touched.begin(), scratch.touched.end());
          TileLeaves leaves;
          std::uint64_t thin = 0;
          for (const std::uint32_t index : scratch.touched) {
            const Accumulator& acc = scratch.cells[index];
            scratch.used[index] = 0;
            const openvdb::Coord ijk(tile_lo.x + static_cast<int>(index % tile),
                                     tile_lo.y + static_cast<int>(index / tile % tile),
                                     tile_lo.z + static_cast<int>(index / tile / tile));
            glm::dvec3 nrm;
            glm::dvec3 color;
            if (acc.area > 0) {
              const double length = glm::length(acc.normal_area);
              if (length < 0.25 * acc.area) {
                nrm = glm::dvec3(acc.best_normal);
                ++thin;
              } else {
                nrm = acc.normal_area / length;
              }
              color = acc.color_area / acc.area;
            } else {
              const double length = glm::length(acc.normal_sum);
              nrm = length > 1e-6 * acc.parts ? acc.normal_sum / length : glm::dvec3(acc.best_normal);
              color = acc.color_sum / static_cast<double>(acc.parts);
            }
            nrm = glm::normalize(nrm);
            // Leaf slot within the tile, and voxel offset within the leaf.
            const openvdb::Coord local = ijk - openvdb::Coord(tile_lo.x, tile_lo.y, tile_lo.z);
            const int leaves_per_axis = std::max(1, tile >> 3);
            const std::size_t slot =
                (static_cast<std::size_t>(local.z() >> 3) * leaves_per_axis + (local.y() >> 3)) * leaves_per_axis +
                (local.x() >> 3);
            const openvdb::Index offset = MaskLeaf::coordToOffset(ijk);
            if (leaves.surface.empty()) {
              const std::size_t slots = static_cast<std::size_t>(leaves_per_axis) * leaves_per_axis * leaves_per_axis;
              leaves.surface.resize(slots);
              leaves.normal.resize(slots);
              if (!uniform.uv) leaves.uv.resize(slots);
              if (!uniform.albedo) leaves.albedo.resize(slots);
              if (!uniform.material) leaves.material.resize(slots);
            }
            const openvdb::Coord leaf_origin(ijk.x() & ~7, ijk.y() & ~7, ijk.z() & ~7);
            if (!leaves.surface[slot]) {
              leaves.surface[slot] = std::make_unique<MaskLeaf>(leaf_origin, false);
              leaves.normal[slot] = std::make_unique<Vec3Leaf>(leaf_origin, result.normal->background());
              if (!uniform.uv) leaves.uv[slot] = std::make_unique<Vec3Leaf>(leaf_origin, result.uv->background());
              if (!uniform.albedo)
                leaves.albedo[slot] = std::make_unique<Vec3Leaf>(leaf_origin, result.albedo->background());
              if (!uniform.material)
                leaves.material[slot] = std::make_unique<Int32Leaf>(leaf_origin, result.material->background());
            }
            leaves.surface[slot]->setValueOn(offset);
            leaves.normal[slot]->setValueOn(offset, openvdb::Vec3f(float(nrm.x), float(nrm.y), float(nrm.z)));
            if (!uniform.uv) leaves.uv[slot]->setValueOn(offset, openvdb::Vec3f(acc.best_uv.x, acc.best_uv.y, 0.0f));
            if (!uniform.albedo)
              leaves.albedo[slot]->setValueOn(offset, openvdb::Vec3f(float(color.x), float(color.y), float(color.z)));
            if (!uniform.material) leaves.material[slot]->setValueOn(offset, acc.material);
          }
          scratch.touched.clear();
          thin_sheets += thin;
          {
            std::lock_guard<std::mutex> lock(merge_mutex);
            for (std::size_t slot = 0; slot < leaves.surface.size(); ++slot) {
              if (!leaves.surface[slot]) continue;
              result.surface->tree().addLeaf(leaves.surface[slot].release());
              result.normal->tree().addLeaf(leaves.normal[slot].release());
              if (!uniform.uv) result.uv->tree().addLeaf(leaves.uv[slot].release());
              if (!uniform.albedo) result.albedo->tree().addLeaf(leaves.albedo[slot].release());
              if (!uniform.material) result.material->tree().addLeaf(leaves.material[slot].release());
            }
          }
          if (options.progress) {
            const std::uint64_t n = tile_starts[g + 1] - tile_starts[g];
            const std::uint64_t before = pairs_done.fetch_add(n);
            const std::uint64_t total = pairs.size(), tris = stats.triangles;
            options.progress->advance((before + n) * tris / total - before * tris / total);
          }
        }
      });

  result.grid = grid;
  if (options.solid) stats.interior_voxels = fill_interior(result);
  stats.voxels = result.surface->activeVoxelCount();
  stats.leaf_nodes = result.surface->tree().leafCount();
  stats.thin_sheet_voxels = thin_sheets;
  if (stats_out) *stats_out = stats;

  result.grid = grid;
  result.bounds_min = {bmin.x, bmin.y, bmin.z};
  result.bounds_max = {bmax.x, bmax.y, bmax.z};
  result.source = source;
  result.parameters = {{"level", level}, {"solid", options.solid}};
  return result;
}

}  // namespace vxp
