// Conservative surface voxelization tile by tile (see surface_voxelizer.h for the method, voxelize.h for the
// rules it implements).
#include "tools/voxelize/surface_voxelizer.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <optional>

#include "tools/common/interrupt.h"
#include "tools/common/progress.h"
#include "tools/voxelize/triangle_box.h"
#include "tools/voxelize/voxelize.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lod_points.h"

namespace vxp {

namespace {

using namespace voxelize_detail;

constexpr std::uint32_t kMaxLevel = 16;
constexpr int kTileBits = 5;
// Slabs and columns are grown by this many voxels on each side (far above the ~1e-11 voxel rounding of a
// clipped vertex), so that rounding never loses a cell the triangle meets.
constexpr double kGrow = 1e-7;
// A piece of more area than this (voxel^2) proves that its cell meets the triangle: growing the slab and the
// column adds at most 4 x 1e-7 x 2.5 / sin(45 degrees) < 1.5e-6 (u and v are not the dominant axis, so the
// triangle's plane crosses their planes at 45 degrees or more). Smaller pieces go to the separating axis test.
constexpr double kSurePiece = 1e-5;
// Corners farther than this outside the grid (voxels) take the cell-by-cell path.
constexpr double kFar = 16777216.0;

bool finite(const std::array<double, 3>& p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

struct PreparedTriangle {
  glm::dvec3 v[3];
  glm::dvec3 unit_normal;
  glm::ivec3 lo, hi;     // the closed cells of its bounding box, clamped to the grid
  std::uint32_t source;  // index in the soup
  bool far;              // a corner more than kFar voxels outside the grid
};

// Everything one voxel accumulates from the triangle parts in its cell, in single precision (a voxel sums a
// handful of parts, in cell units: float keeps ~1e-7 of a cell). Each part weighs its area plus kTouch, so
// that a cell met only along an edge or at a point (every part of zero area) weighs its parts equally, and
// the same sums serve both cases. One cache line.
struct alignas(64) Accumulator {
  glm::vec3 normal;    // sum of weight * unit normal
  float weight;        // sum of weights
  glm::vec3 centroid;  // sum of weight * part centroid (relative to the cell's minimum corner)
  float best_area;     // the largest part so far (-1: none)
  glm::vec3 color;     // sum of weight * linear colour (albedo not uniform)
  std::uint32_t best;  // prepared triangle of the largest part
  glm::vec2 best_uv;
};
static_assert(sizeof(Accumulator) == 64);
// Far below any real part (a piece of 1e-20 voxel^2 is already beneath double rounding) and far above
// float's smallest normal number, so sums of it stay exact in relative terms.
constexpr float kTouch = 1e-30f;

// The materials of one voxel's parts, for the material that covers most of it (voxelize.h): per material the
// summed weight of its parts, and its largest part's uv (so that uv and material come from the same part). Kept
// only where materials differ between triangles. Four materials meet in a cell at most in practice; a fifth
// takes the slot of the lightest one if its part alone outweighs that slot, so the choice stays deterministic.
struct MaterialTally {
  static constexpr int kSlots = 4;
  struct Slot {
    std::int32_t material;
    float weight;     // sum of its parts' weights (area + kTouch)
    float best_area;  // its largest part
    glm::vec2 best_uv;
  };
  Slot slots[kSlots];
  int count;

  void add(std::int32_t material, float weight, float area, const glm::vec2& uv) {
    for (int i = 0; i < count; ++i)
      if (slots[i].material == material) {
        slots[i].weight += weight;
        if (area > slots[i].best_area) {
          slots[i].best_area = area;
          slots[i].best_uv = uv;
        }
        return;
      }
    if (count < kSlots) {
      slots[count++] = {material, weight, area, uv};
      return;
    }
    int lightest = 0;
    for (int i = 1; i < kSlots; ++i)
      if (slots[i].weight < slots[lightest].weight) lightest = i;
    if (weight > slots[lightest].weight) slots[lightest] = {material, weight, area, uv};
  }
  // The heaviest slot; the first of equal ones (the material met first in triangle order).
  const Slot& majority() const {
    int best = 0;
    for (int i = 1; i < count; ++i)
      if (slots[i].weight > slots[best].weight) best = i;
    return slots[best];
  }
};

struct Scratch {
  std::vector<Accumulator> cells;      // indexed by the local Morton code
  std::vector<MaterialTally> tallies;  // the same, where materials differ (else empty)
  std::vector<std::uint64_t> used;     // a bit per cell
};

// Barycentric coordinates (of corners 1 and 2) of a point in the triangle's plane.
glm::dvec2 barycentric(const PreparedTriangle& p, const glm::dvec3& x) {
  const glm::dvec3 e1 = p.v[1] - p.v[0], e2 = p.v[2] - p.v[0], d = x - p.v[0];
  const double d00 = glm::dot(e1, e1), d01 = glm::dot(e1, e2), d11 = glm::dot(e2, e2);
  const double inv = 1.0 / (d00 * d11 - d01 * d01);
  const double d20 = glm::dot(d, e1), d21 = glm::dot(d, e2);
  return {(d11 * d20 - d01 * d21) * inv, (d00 * d21 - d01 * d20) * inv};
}

template <typename T>
T interpolate(const T* corner, const glm::dvec2& b) {
  return static_cast<float>(1.0 - b.x - b.y) * corner[0] + static_cast<float>(b.x) * corner[1] +
         static_cast<float>(b.y) * corner[2];
}

UniformAttributes uniformity_of(const TriangleSoup& soup) {
  UniformAttributes u;
  u.uv = !soup.has_uvs();
  std::vector<bool> used(soup.materials.size(), false);
  for (const std::int32_t m : soup.material)
    if (m >= 0 && static_cast<std::size_t>(m) < used.size()) used[m] = true;
  if (soup.material.empty() && !used.empty()) used[0] = true;
  int first = -1;
  u.material = u.albedo = true;
  if (soup.has_colors()) u.albedo = false;
  for (std::size_t m = 0; m < used.size(); ++m) {
    if (!used[m]) continue;
    const Material& material = soup.materials[m];
    if (material.texture >= 0) u.albedo = false;
    if (first < 0) {
      first = static_cast<int>(m);
      u.material_value = first;
      u.albedo_value = {material.base_color_factor[0], material.base_color_factor[1], material.base_color_factor[2]};
    } else {
      u.material = false;
      if (material.base_color_factor != soup.materials[first].base_color_factor) u.albedo = false;
    }
  }
  return u;
}

// Keeps the part of `in` with x[axis] <= at (below) or x[axis] >= at (!below), vertices on the plane included,
// new vertices exactly on it. Returns `in` when every vertex is kept, else `out` (empty when none is).
const Polygon* clip(const Polygon* in, Polygon* out, int axis, double at, bool below) {
  double d[12];
  bool all = true, any = false;
  for (int i = 0; i < in->n; ++i) {
    d[i] = below ? at - in->v[i][axis] : in->v[i][axis] - at;
    all &= d[i] >= 0;
    any |= d[i] >= 0;
  }
  if (all) return in;
  out->n = 0;
  if (!any) return out;
  for (int i = 0; i < in->n; ++i) {
    const int j = i + 1 == in->n ? 0 : i + 1;
    if (d[i] >= 0) out->v[out->n++] = in->v[i];
    if ((d[i] >= 0) != (d[j] >= 0)) {
      glm::dvec3 x = in->v[i] + d[i] / (d[i] - d[j]) * (in->v[j] - in->v[i]);
      x[axis] = at;
      out->v[out->n++] = x;
    }
  }
  return out;
}

// A pair of buffers that successive clips of one polygon alternate between.
struct ClipChain {
  Polygon buffers[2];
  int next = 0;
  const Polygon* apply(const Polygon* in, int axis, double at, bool below) {
    const Polygon* out = clip(in, &buffers[next], axis, at, below);
    if (out == &buffers[next]) next ^= 1;
    return out;
  }
};

void axis_range(const Polygon& p, int axis, double& lo, double& hi) {
  lo = INFINITY;
  hi = -INFINITY;
  for (int i = 0; i < p.n; ++i) {
    lo = std::min(lo, p.v[i][axis]);
    hi = std::max(hi, p.v[i][axis]);
  }
}

// Morton code of a coordinate 0..63 along one axis, spread into every third bit.
constexpr std::array<std::uint32_t, 64> spread_table() {
  std::array<std::uint32_t, 64> t{};
  for (std::uint32_t i = 0; i < 64; ++i)
    for (int b = 0; b < 6; ++b) t[i] |= ((i >> b) & 1u) << (3 * b);
  return t;
}
constexpr std::array<std::uint32_t, 64> kSpread = spread_table();

}  // namespace

struct SurfaceVoxelizer::Impl {
  const TriangleSoup& soup;
  std::vector<PreparedTriangle> triangles;
  std::vector<std::uint64_t> pairs;  // tile Morton code << 32 | triangle, sorted
  VoxelizeStats stats;
  bool has_uvs = false;
  bool needs_uv = false;        // uv is not uniform
  bool needs_colour = false;    // albedo is not uniform
  bool needs_material = false;  // material is not uniform
  bool has_colors = false;      // the soup has vertex colours
  bool has_normals = false;     // the soup has the file's own normals
  std::atomic<std::uint64_t> pairs_done{0}, voxels{0}, thin_sheets{0};
  tbb::enumerable_thread_specific<Scratch> scratch;

  explicit Impl(const TriangleSoup& s, std::size_t tile_cells)
      : soup(s), scratch([tile_cells] {
          Scratch scratch;
          scratch.cells.resize(tile_cells);
          scratch.used.assign((tile_cells + 63) / 64, 0);
          return scratch;
        }) {}
};

SurfaceVoxelizer::SurfaceVoxelizer(const TriangleSoup& soup, const VoxelizeOptions& options,
                                   const std::string& source) {
  grid_ = options.grid ? *options.grid : padded_bounding_grid(soup, options.level, source);
  const std::uint32_t level = grid_.finest_level;
  if (level < 1 || level > kMaxLevel)
    throw Error(ErrorKind::usage, "level " + std::to_string(level) + " is out of range");
  tile_bits_ = std::min<int>(kTileBits, static_cast<int>(level));
  const int tile = 1 << tile_bits_;
  impl_ = new Impl(soup, std::size_t(1) << (3 * tile_bits_));
  Impl& im = *impl_;
  im.stats.triangles = soup.triangle_count();
  const int cells = 1 << level;
  const glm::dvec3 origin(grid_.origin[0], grid_.origin[1], grid_.origin[2]);
  const double inv_size = 1.0 / grid_.voxel_size;

  // 1. Triangles in voxel coordinates; non-finite and zero-area ones skipped and counted.
  im.triangles.reserve(soup.triangle_count());
  glm::dvec3 bmin(INFINITY), bmax(-INFINITY);
  for (std::size_t t = 0; t < soup.triangle_count(); ++t) {
    const auto* c = &soup.corners[3 * t];
    if (!finite(c[0]) || !finite(c[1]) || !finite(c[2])) {
      ++im.stats.skipped_non_finite;
      continue;
    }
    PreparedTriangle p;
    p.far = false;
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 object(c[k][0], c[k][1], c[k][2]);
      bmin = glm::min(bmin, object);
      bmax = glm::max(bmax, object);
      p.v[k] = (object - origin) * inv_size;
      for (int a = 0; a < 3; ++a) p.far |= !(p.v[k][a] >= -kFar && p.v[k][a] <= cells + kFar);
    }
    const glm::dvec3 n = glm::cross(p.v[1] - p.v[0], p.v[2] - p.v[0]);
    const double length = glm::length(n);
    if (!(length > 0)) {
      ++im.stats.skipped_degenerate;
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
    im.triangles.push_back(p);
  }
  if (im.triangles.empty())
    throw_bad_input(source, "", "no triangle with finite coordinates and non-zero area to voxelize");
  bounds_min_ = {bmin.x, bmin.y, bmin.z};
  bounds_max_ = {bmax.x, bmax.y, bmax.z};

  // 2. Bin triangles into the tiles whose closed box they meet: (tile Morton code << 32 | triangle), sorted.
  auto tiles_of = [&](const PreparedTriangle& p, auto&& emit) {
    const glm::ivec3 tlo = p.lo >> tile_bits_, thi = p.hi >> tile_bits_;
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
  std::vector<std::uint64_t> offsets(im.triangles.size() + 1, 0);
  tbb::parallel_for(std::size_t(0), im.triangles.size(), [&](std::size_t i) {
    std::uint64_t n = 0;
    tiles_of(im.triangles[i], [&](const glm::ivec3&) { ++n; });
    offsets[i + 1] = n;
  });
  for (std::size_t i = 0; i < im.triangles.size(); ++i) offsets[i + 1] += offsets[i];
  im.pairs.resize(offsets.back());
  tbb::parallel_for(std::size_t(0), im.triangles.size(), [&](std::size_t i) {
    std::uint64_t at = offsets[i];
    tiles_of(im.triangles[i], [&](const glm::ivec3& t) {
      im.pairs[at++] =
          morton_code(static_cast<std::uint32_t>(t.x), static_cast<std::uint32_t>(t.y), static_cast<std::uint32_t>(t.z))
              << 32 |
          i;
    });
  });
  std::vector<std::uint64_t>().swap(offsets);
  tbb::parallel_sort(im.pairs.begin(), im.pairs.end());
  im.stats.triangle_tile_pairs = im.pairs.size();
  for (std::size_t i = 0; i < im.pairs.size(); ++i)
    if (i == 0 || (im.pairs[i] >> 32) != (im.pairs[i - 1] >> 32)) tile_starts_.push_back(i);
  tile_starts_.push_back(im.pairs.size());

  uniform_ = uniformity_of(soup);
  im.has_uvs = soup.has_uvs();
  im.needs_uv = !uniform_.uv;
  im.needs_colour = !uniform_.albedo;
  im.needs_material = !uniform_.material;
  im.has_colors = soup.has_colors();
  im.has_normals = soup.has_normals();
}

SurfaceVoxelizer::~SurfaceVoxelizer() { delete impl_; }

std::uint64_t SurfaceVoxelizer::tile_code(std::size_t i) const { return impl_->pairs[tile_starts_[i]] >> 32; }

VoxelizeStats SurfaceVoxelizer::stats() const {
  VoxelizeStats s = impl_->stats;
  s.voxels = impl_->voxels.load();
  s.thin_sheet_voxels = impl_->thin_sheets.load();
  return s;
}

void SurfaceVoxelizer::voxelize_tile(std::size_t g, std::vector<SurfaceVoxel>& out, Progress* progress) const {
  throw_if_interrupted();
  Impl& im = *impl_;
  const TriangleSoup& soup = im.soup;
  Scratch& scratch = im.scratch.local();
  if (im.needs_material && scratch.tallies.size() != scratch.cells.size()) scratch.tallies.resize(scratch.cells.size());
  const int tile = 1 << tile_bits_;
  const glm::u32vec3 tile_coord = morton_decode(tile_code(g));
  const glm::ivec3 tile_lo = glm::ivec3(tile_coord) * tile;
  const glm::ivec3 tile_hi = tile_lo + (tile - 1);
  const std::uint64_t code_base = tile_code(g) << (3 * tile_bits_);

  // One part of a triangle in a cell: `area` in voxel^2, `centroid` in voxel coordinates.
  auto accumulate = [&](const PreparedTriangle& p, std::uint32_t triangle, const glm::ivec3& voxel, double area,
                        const glm::dvec3& centroid, const glm::vec2* uv, const glm::vec4* colors,
                        const glm::vec3* normals, std::int32_t material_id, const Material& material,
                        const Texture* texture) {
    const glm::ivec3 local = voxel - tile_lo;
    const std::uint32_t index = kSpread[local.x] | kSpread[local.y] << 1 | kSpread[local.z] << 2;
    Accumulator& acc = scratch.cells[index];
    std::uint64_t& word = scratch.used[index >> 6];
    if (!(word >> (index & 63) & 1)) {
      word |= std::uint64_t(1) << (index & 63);
      acc = Accumulator{};
      acc.best_area = -1;
      if (im.needs_material) scratch.tallies[index].count = 0;
    }
    const float a = static_cast<float>(area);
    const float weight = a + kTouch;
    glm::vec2 part_uv(0.0f);
    const bool vertex_colour = im.needs_colour && colors;
    glm::dvec2 b(0.0);
    if (im.needs_uv || texture || vertex_colour || normals) b = barycentric(p, centroid);  // of the part's centroid
    // The file's own normal interpolated at the part's centroid where it has them (what the reference draws),
    // else the triangle's (its winding's) normal.
    glm::vec3 part_normal(p.unit_normal);
    if (normals) {
      const glm::vec3 n = interpolate(normals, b);
      const float length = glm::length(n);
      if (length > 1e-6f && std::isfinite(length)) part_normal = n / length;
    }
    acc.normal += weight * part_normal;
    acc.weight += weight;
    acc.centroid += weight * glm::vec3(centroid - glm::dvec3(voxel));
    if (im.needs_uv || texture) part_uv = interpolate(uv, b);
    if (im.needs_colour) {
      glm::vec3 color(material.base_color_factor[0], material.base_color_factor[1], material.base_color_factor[2]);
      if (texture) {
        const auto sample = texture->sample_bilinear(part_uv.x, part_uv.y, material.wrap_s, material.wrap_t);
        color *= glm::vec3(sample[0], sample[1], sample[2]);
      }
      if (vertex_colour) color *= glm::vec3(interpolate(colors, b));
      acc.color += weight * color;
    }
    if (a > acc.best_area) {
      acc.best_area = a;
      acc.best = triangle;
      acc.best_uv = part_uv;
    }
    if (im.needs_material) scratch.tallies[index].add(material_id, weight, a, part_uv);
  };

  for (std::size_t pi = tile_starts_[g]; pi < tile_starts_[g + 1]; ++pi) {
    const std::uint32_t triangle = static_cast<std::uint32_t>(im.pairs[pi] & 0xffffffffu);
    const PreparedTriangle& p = im.triangles[triangle];
    const glm::ivec3 lo = glm::max(p.lo, tile_lo), hi = glm::min(p.hi, tile_hi);
    const std::int32_t material_id = soup.material.empty() ? 0 : soup.material[p.source];
    const Material& material =
        soup.materials[std::clamp<std::int32_t>(material_id, 0, static_cast<std::int32_t>(soup.materials.size()) - 1)];
    const Texture* texture = im.needs_colour && material.texture >= 0 ? &soup.textures[material.texture] : nullptr;
    glm::vec2 uv[3] = {glm::vec2(0.0f), glm::vec2(0.0f), glm::vec2(0.0f)};
    if (im.has_uvs)
      for (int k = 0; k < 3; ++k) uv[k] = {soup.uvs[3 * p.source + k][0], soup.uvs[3 * p.source + k][1]};
    glm::vec4 colors[3];
    if (im.has_colors)
      for (int k = 0; k < 3; ++k) {
        const auto& c = soup.colors[3 * p.source + k];
        colors[k] = {c[0], c[1], c[2], c[3]};
      }
    const glm::vec4* corner_colors = im.has_colors ? colors : nullptr;
    glm::vec3 file_normals[3];
    if (im.has_normals)
      for (int k = 0; k < 3; ++k) {
        const auto& n = soup.normals[3 * p.source + k];
        file_normals[k] = {n[0], n[1], n[2]};
      }
    const glm::vec3* corner_normals = im.has_normals ? file_normals : nullptr;
    // MASK: a part counts only if it is opaque somewhere (voxelize.h): alpha at its centroid or a vertex.
    const bool masked = material.alpha_mode == AlphaMode::mask;
    const Texture* alpha_texture = masked && material.texture >= 0 && !soup.textures[material.texture].alpha.empty()
                                       ? &soup.textures[material.texture]
                                       : nullptr;
    auto opaque_at = [&](const glm::dvec3& x) {
      const glm::dvec2 b = barycentric(p, x);
      float alpha = material.base_alpha;
      if (alpha_texture) {
        const glm::vec2 at = interpolate(uv, b);
        alpha *= alpha_texture->sample_alpha(at.x, at.y, material.wrap_s, material.wrap_t);
      }
      if (corner_colors) alpha *= interpolate(corner_colors, b).w;
      return alpha >= material.alpha_cutoff;
    };
    auto opaque_part = [&](const Polygon& part, const glm::dvec3& centroid, const glm::dvec3& offset) {
      if (!masked) return true;
      if (opaque_at(centroid)) return true;
      for (int i = 0; i < part.n; ++i)
        if (opaque_at(part.v[i] + offset)) return true;
      return false;
    };
    std::optional<TriangleAxes> axes;  // built on the first piece too small to prove its cell met
    auto meets = [&](const glm::ivec3& voxel) {
      if (!axes) axes.emplace(p.v[0], p.v[1], p.v[2]);
      return axes->overlaps(glm::dvec3(voxel) + 0.5, 0.5);
    };
    const glm::dvec3& n = p.unit_normal;
    const int w = std::abs(n.x) >= std::abs(n.y) ? (std::abs(n.x) >= std::abs(n.z) ? 0 : 2)
                                                 : (std::abs(n.y) >= std::abs(n.z) ? 1 : 2);
    const int u = (w + 1) % 3, v = (w + 2) % 3;

    if (p.far) {
      // Cell by cell: the plane bounds each column's cells (widened by the corners' distance from the plane
      // computed from the unit normal, which for slivers is only as accurate as their short edge), the
      // separating axis test decides, the part is the triangle clipped to the cell.
      const double plane = glm::dot(n, p.v[0]);
      double off_plane = 0;
      for (int k = 1; k < 3; ++k) off_plane = std::max(off_plane, std::abs(glm::dot(n, p.v[k]) - plane));
      const double margin = 1e-6 + off_plane / std::abs(n[w]);
      for (int a = lo[u]; a <= hi[u]; ++a)
        for (int b = lo[v]; b <= hi[v]; ++b) {
          double wmin = INFINITY, wmax = -INFINITY;
          for (int corner = 0; corner < 4; ++corner) {
            const double xw = (plane - n[u] * (a + (corner & 1)) - n[v] * (b + (corner >> 1))) / n[w];
            wmin = std::min(wmin, xw);
            wmax = std::max(wmax, xw);
          }
          const int first = static_cast<int>(std::max<double>(lo[w], std::ceil(wmin - margin) - 1));
          const int last = static_cast<int>(std::min<double>(hi[w], std::floor(wmax + margin)));
          for (int c = first; c <= last; ++c) {
            glm::ivec3 voxel;
            voxel[u] = a;
            voxel[v] = b;
            voxel[w] = c;
            if (!meets(voxel)) continue;
            const glm::dvec3 corner(voxel);
            const Polygon part = clip_to_unit_box(p.v[0] - corner, p.v[1] - corner, p.v[2] - corner);
            double area;
            glm::dvec3 centroid;
            area_and_centroid(part, n, area, centroid);
            if (part.n == 0) centroid = glm::clamp(p.v[0] - corner, 0.0, 1.0);
            if (!opaque_part(part, centroid + corner, corner)) continue;
            accumulate(p, triangle, voxel, area, centroid + corner, uv, corner_colors, corner_normals, material_id,
                       material, texture);
          }
        }
      continue;
    }

    // Slabs along u, columns along v, cells along w (see the header).
    Polygon whole;
    whole.n = 3;
    for (int k = 0; k < 3; ++k) whole.v[k] = p.v[k];
    const double inv_nw = 1.0 / std::abs(n[w]);
    ClipChain slabs, columns, cells;
    Polygon slab_buffer, column_buffer, piece_buffer;
    const Polygon* rest_u = slabs.apply(&whole, u, lo[u] - kGrow, false);
    for (int a = lo[u]; a <= hi[u] && rest_u->n > 0; ++a) {
      const Polygon* slab = clip(rest_u, &slab_buffer, u, a + 1 + kGrow, true);
      if (slab->n > 0) {
        double vmin, vmax;
        axis_range(*slab, v, vmin, vmax);
        const int b0 = std::max<int>(lo[v], static_cast<int>(std::ceil(vmin - kGrow)) - 1);
        const int b1 = std::min<int>(hi[v], static_cast<int>(std::floor(vmax + kGrow)));
        const Polygon* rest_v = b0 <= b1 ? columns.apply(slab, v, b0 - kGrow, false) : slab;
        for (int b = b0; b <= b1 && rest_v->n > 0; ++b) {
          const Polygon* column = clip(rest_v, &column_buffer, v, b + 1 + kGrow, true);
          if (column->n > 0) {
            double wmin, wmax;
            axis_range(*column, w, wmin, wmax);
            const int c0 = std::max<int>(lo[w], static_cast<int>(std::ceil(wmin - kGrow)) - 1);
            const int c1 = std::min<int>(hi[w], static_cast<int>(std::floor(wmax + kGrow)));
            const Polygon* rest_w = c0 <= c1 ? cells.apply(column, w, c0, false) : column;
            for (int c = c0; c <= c1; ++c) {
              const Polygon* piece = clip(rest_w, &piece_buffer, w, c + 1, true);
              glm::ivec3 voxel;
              voxel[u] = a;
              voxel[v] = b;
              voxel[w] = c;
              // Area (from the projection on the u-v plane) and centroid of the piece.
              double area = 0;
              glm::dvec3 centroid(0.0);
              if (piece->n >= 3) {
                const glm::dvec3& o = piece->v[0];
                double twice = 0;
                glm::dvec3 weighted(0.0);
                for (int i = 1; i + 1 < piece->n; ++i) {
                  const glm::dvec3 e = piece->v[i] - o, f = piece->v[i + 1] - o;
                  const double cross = e[u] * f[v] - e[v] * f[u];
                  twice += cross;
                  weighted += cross * (o + piece->v[i] + piece->v[i + 1]);
                }
                area = 0.5 * std::abs(twice) * inv_nw;
                if (twice != 0) centroid = weighted / (3.0 * twice);
              }
              if (!(area > kSurePiece) && !meets(voxel)) {
                if (c < c1) rest_w = cells.apply(rest_w, w, c + 1, false);
                continue;
              }
              if (piece->n > 0 && (piece->n < 3 || !(area > 0))) {
                centroid = glm::dvec3(0.0);
                for (int i = 0; i < piece->n; ++i) centroid += piece->v[i];
                centroid /= static_cast<double>(piece->n);
              } else if (piece->n == 0) {
                centroid = glm::clamp(p.v[0], glm::dvec3(voxel), glm::dvec3(voxel) + 1.0);  // met by the test alone
              }
              if (opaque_part(*piece, centroid, glm::dvec3(0.0)))
                accumulate(p, triangle, voxel, area, centroid, uv, corner_colors, corner_normals, material_id, material,
                           texture);
              if (c < c1) rest_w = cells.apply(rest_w, w, c + 1, false);
            }
          }
          if (b < b1) rest_v = columns.apply(rest_v, v, b + 1 - kGrow, false);
        }
      }
      if (a < hi[u]) rest_u = slabs.apply(rest_u, u, a + 1 - kGrow, false);
    }
  }

  // Finish the used cells, in Morton order, into voxels.
  std::uint64_t thin = 0, count = 0;
  const glm::vec3 uniform_albedo = uniform_.albedo_value;
  for (std::size_t word_index = 0; word_index < scratch.used.size(); ++word_index) {
    std::uint64_t word = scratch.used[word_index];
    scratch.used[word_index] = 0;
    while (word) {
      const std::uint32_t index = static_cast<std::uint32_t>(word_index * 64 + std::countr_zero(word));
      word &= word - 1;
      const Accumulator& acc = scratch.cells[index];
      const PreparedTriangle& best = im.triangles[acc.best];
      SurfaceVoxel voxel;
      voxel.code = code_base | index;
      // Opposite sides of a thin sheet (or a sharp fold) nearly cancel: show the largest part's side.
      const float length = glm::length(acc.normal);
      glm::vec3 nrm = acc.normal / length;
      if (!(length >= 0.25f * acc.weight)) {
        nrm = glm::vec3(best.unit_normal);
        ++thin;
      }
      const glm::vec3 color = acc.color / acc.weight, centroid = acc.centroid / acc.weight;
      voxel.normal = glm::normalize(nrm);
      voxel.albedo = im.needs_colour ? color : uniform_albedo;
      voxel.uv = acc.best_uv;
      voxel.material = soup.material.empty() ? 0 : soup.material[best.source];
      if (im.needs_material) {  // the material covering most of the cell, and its largest part's uv
        const MaterialTally::Slot& majority = scratch.tallies[index].majority();
        voxel.material = majority.material;
        voxel.uv = majority.best_uv;
      }
      voxel.centroid = glm::clamp(centroid, 0.0f, 1.0f) - 0.5f;
      out.push_back(voxel);
      ++count;
    }
  }
  im.thin_sheets += thin;
  im.voxels += count;
  if (progress) {
    const std::uint64_t n = tile_starts_[g + 1] - tile_starts_[g];
    const std::uint64_t before = im.pairs_done.fetch_add(n);
    const std::uint64_t total = im.pairs.size(), tris = im.stats.triangles;
    progress->advance((before + n) * tris / total - before * tris / total);
  }
}

}  // namespace vxp
