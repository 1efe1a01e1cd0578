// The SVO ray tracer of the `raytrace` baseline: GpuSvo's node buffer against the package's points, and
// svo_traversal.glsl's first hits against a brute-force CPU reference that intersects the ray with
// every occupied cell of the level (read from lod_points, not from the masks the GPU walks).
//
// The packages are written by the octree stage's own code (build_svo, write_svo_nodes, write_lod_points)
// from analytic voxel sets, so the test also checks that the producer's node and point numbering is the
// one the traversal assumes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <epoxy/gl.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <span>
#include <sstream>
#include <unordered_set>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat4x4.hpp>

#include "test_support.h"
#include "tools/svo/package_sections.h"
#include "tools/svo/sparse_voxel_octree.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lod_points.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"
#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/runtime/gpu_svo.h"
#include "vxp/runtime/shader_program.h"

using namespace vxp;

namespace {

constexpr std::uint32_t kFinest = 7;
constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;
// Ties: a cell the ray passes within kTie of (normalized units) may be the hit, and one it crosses with
// kTie to spare must be. kTieT is the slack on t itself (float rounding of a well-conditioned crossing).
constexpr double kTie = 1e-5;
constexpr double kTieT = 1e-5;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint32_t kVisitCapacity = 256;  // cells of each ray's walk read back for the path checks

// ---------------------------------------------------------------------------------------------------
// Packages

using CellTest = std::function<bool(const glm::dvec3& lo, double size)>;

std::vector<FinestVoxel> voxels_where(std::uint32_t level, const CellTest& occupied) {
  const std::uint32_t n = 1u << level;
  const double size = 2.0 / n;
  std::vector<FinestVoxel> out;
  for (std::uint32_t z = 0; z < n; ++z)
    for (std::uint32_t y = 0; y < n; ++y)
      for (std::uint32_t x = 0; x < n; ++x)
        if (occupied(glm::dvec3(x, y, z) * size - 1.0, size)) out.push_back(FinestVoxel{.cell = {x, y, z}});
  return out;
}

// The cells the sphere's surface crosses (nearest box point inside, farthest outside): a hollow shell.
bool sphere_shell(const glm::dvec3& lo, double size) {
  const glm::dvec3 centre(0.04, -0.03, 0.02);
  const double radius = 0.78;
  double near2 = 0, far2 = 0;
  for (int a = 0; a < 3; ++a) {
    const double l = lo[a] - centre[a], h = l + size;
    const double nearest = std::clamp(0.0, l, h), farthest = std::abs(l) > std::abs(h) ? l : h;
    near2 += nearest * nearest;
    far2 += farthest * farthest;
  }
  return near2 <= radius * radius && far2 >= radius * radius;
}

// A solid torus, tilted about x: every cell whose centre is within half a diagonal of it.
bool solid_torus(const glm::dvec3& lo, double size) {
  const glm::dvec3 q = lo + size / 2 - glm::dvec3(-0.02, 0.03, -0.05);
  const double c = std::cos(0.5), s = std::sin(0.5);
  const glm::dvec3 p(q.x, c * q.y + s * q.z, -s * q.y + c * q.z);
  const double ring = std::hypot(p.x, p.y) - 0.55;
  return std::hypot(ring, p.z) - 0.25 <= 0.5 * std::sqrt(3.0) * size;
}

void write_octree_package(const std::filesystem::path& path, std::span<const FinestVoxel> voxels,
                          std::uint32_t finest_level) {
  const SparseVoxelOctree svo = build_svo(voxels, finest_level);
  PackageWriter writer(path);
  Metadata metadata;
  metadata.source_file = "analytic";
  metadata.bounds_min = {-1, -1, -1};
  metadata.bounds_max = {1, 1, 1};
  metadata.grid.finest_level = finest_level;
  metadata.grid.origin = {-1, -1, -1};
  metadata.grid.voxel_size = 2.0 / (1u << finest_level);
  write_metadata(writer, metadata);
  write_svo_nodes(writer, svo);
  write_lod_points(writer, svo);
  writer.commit();
}

std::vector<glm::u32vec3> level_cells(const PackageReader& reader, std::uint32_t level) {
  if (!reader.find(pkg::SectionKind::lod_points, level)) return {};
  std::vector<glm::u32vec3> cells;
  for (const PointRecord& r : read_lod_points(reader, level)) cells.emplace_back(r.x, r.y, r.z);
  return cells;
}

// ---------------------------------------------------------------------------------------------------
// The GPU side: svo_traversal_test.comp over a batch of rays.

struct TestRay {
  glm::vec4 origin_t_begin;
  glm::vec4 direction_t_end;
};
struct TestHit {
  std::uint32_t hit;
  std::uint32_t point_id;
  float t_hit;
  std::uint32_t steps;
};
static_assert(sizeof(TestRay) == 32 && sizeof(TestHit) == 16);

struct Visit {
  glm::u32vec3 cell;
  std::uint32_t level;
  float t;
};
struct Traced {
  std::vector<TestHit> hits;
  std::vector<std::vector<Visit>> paths;  // per ray, the first `visit_capacity` cells the walk looked at
};

Traced trace(const GpuSvo& svo, const std::vector<TestRay>& rays, std::uint32_t visit_capacity = 0) {
  const ShaderProgram program({"svo_traversal_test.comp"});
  const std::size_t visits = std::max<std::size_t>(rays.size() * visit_capacity, 1);
  GLuint buffers[4];
  glCreateBuffers(4, buffers);
  glNamedBufferStorage(buffers[0], static_cast<GLsizeiptr>(rays.size() * sizeof(TestRay)), rays.data(), 0);
  glNamedBufferStorage(buffers[1], static_cast<GLsizeiptr>(rays.size() * sizeof(TestHit)), nullptr, 0);
  glNamedBufferStorage(buffers[2], static_cast<GLsizeiptr>(visits * sizeof(glm::uvec4)), nullptr, 0);
  glNamedBufferStorage(buffers[3], static_cast<GLsizeiptr>(visits * sizeof(float)), nullptr, 0);
  program.use();
  svo.bind(program);
  glUniform1ui(program.uniform("ray_count"), static_cast<GLuint>(rays.size()));
  glUniform1ui(program.uniform("visit_capacity"), visit_capacity);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, buffers[0]);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, buffers[1]);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, buffers[2]);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, buffers[3]);
  glDispatchCompute(static_cast<GLuint>((rays.size() + 63) / 64), 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  Traced out;
  out.hits.resize(rays.size());
  glGetNamedBufferSubData(buffers[1], 0, static_cast<GLsizeiptr>(rays.size() * sizeof(TestHit)), out.hits.data());
  if (visit_capacity) {
    std::vector<glm::uvec4> cells(visits);
    std::vector<float> ts(visits);
    glGetNamedBufferSubData(buffers[2], 0, static_cast<GLsizeiptr>(visits * sizeof(glm::uvec4)), cells.data());
    glGetNamedBufferSubData(buffers[3], 0, static_cast<GLsizeiptr>(visits * sizeof(float)), ts.data());
    out.paths.resize(rays.size());
    for (std::size_t r = 0; r < rays.size(); ++r)
      for (std::uint32_t k = 0; k < std::min(out.hits[r].steps, visit_capacity); ++k) {
        const glm::uvec4 c = cells[r * visit_capacity + k];
        out.paths[r].push_back({glm::u32vec3(c), c.w, ts[r * visit_capacity + k]});
      }
  }
  glDeleteBuffers(4, buffers);
  check_gl("svo_traversal_test dispatch");
  return out;
}

// ---------------------------------------------------------------------------------------------------
// The CPU reference.

// The shader's nudge_direction, in float like the shader: the reference intersects the same ray.
glm::vec3 nudged(glm::vec3 d) {
  const float tiny = 9.094947e-13f;  // 2^-40
  for (int a = 0; a < 3; ++a)
    if (std::abs(d[a]) < tiny) d[a] = d[a] < 0.0f ? -tiny : tiny;
  return d;
}

struct Interval {
  double entry, exit;
};

const double kNudge = std::ldexp(1.0, -40);  // nudge_direction's smallest component

// The t interval of the ray in the box [lo - grow, hi + grow] (grow < 0 shrinks), within [tb, te].
// Along an axis whose component was nudged the ray lies in a plane for every t that matters, exactly
// (no tolerance): a grown box contains it if the closed box does (it touches the box), a shrunk one only
// if the ray is on the side it drifts to (the side the walk must look at; -0.0 drifts to +).
Interval box_interval(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& lo, const glm::dvec3& hi, double grow,
                      double tb, double te) {
  Interval r{tb, te};
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) <= kNudge) {
      const bool inside = grow > 0   ? lo[a] <= o[a] && o[a] <= hi[a]
                          : d[a] > 0 ? lo[a] <= o[a] && o[a] < hi[a]
                                     : lo[a] < o[a] && o[a] <= hi[a];
      if (!inside) return {kInf, -kInf};
      continue;
    }
    double t0 = (lo[a] - grow - o[a]) / d[a], t1 = (hi[a] + grow - o[a]) / d[a];
    if (t0 > t1) std::swap(t0, t1);
    r.entry = std::max(r.entry, t0);
    r.exit = std::min(r.exit, t1);
  }
  return r;
}

struct Scene {
  std::uint32_t level = 0;
  std::vector<glm::u32vec3> cells;  // by point id
  // occupied[l]: Morton codes of the occupied cells of level l <= level (for the path checks).
  std::vector<std::unordered_set<std::uint64_t>> occupied;

  double cell_size(std::uint32_t l) const { return 2.0 / double(1u << l); }
  double cell_size() const { return cell_size(level); }
  glm::dvec3 lo(const glm::u32vec3& c, std::uint32_t l) const { return glm::dvec3(c) * cell_size(l) - 1.0; }
  glm::dvec3 lo(const glm::u32vec3& c) const { return lo(c, level); }
  bool is_occupied(const glm::u32vec3& c, std::uint32_t l) const {
    return occupied.at(l).count(morton_code(c.x, c.y, c.z)) != 0;
  }
};

std::vector<glm::u32vec3> level_cells(const PackageReader& reader, std::uint32_t level);

Scene scene_of(const PackageReader& reader, std::uint32_t level) {
  Scene scene{level, level_cells(reader, level), {}};
  for (std::uint32_t l = 0; l <= level; ++l) {
    scene.occupied.emplace_back();
    for (const auto& c : level_cells(reader, l)) scene.occupied.back().insert(morton_code(c.x, c.y, c.z));
  }
  return scene;
}

// What the CPU says about one ray: `certain` is the earliest t at which the ray is inside an occupied
// cell with kTie to spare on every side (kInf if no cell is crossed that surely); the GPU must report
// a hit no later than that, or a miss only if there is none.
struct Verdict {
  bool ok;
  std::string why;
  bool tie = false;  // accepted, but not the reference's own first certain cell (or a miss of none)
};

// check_t false: judge the point id alone (raytrace.comp does not write t).
Verdict judge(const Scene& scene, const TestRay& ray, const TestHit& hit, bool check_t = true) {
  const glm::dvec3 o(glm::vec3(ray.origin_t_begin));
  const glm::dvec3 d(nudged(glm::vec3(ray.direction_t_end)));
  const double tb = ray.origin_t_begin.w, te = ray.direction_t_end.w;
  const double size = scene.cell_size();
  double certain = kInf;
  std::uint32_t certain_id = kEmpty;
  for (std::uint32_t id = 0; id < scene.cells.size(); ++id) {
    const glm::dvec3 lo = scene.lo(scene.cells[id]);
    const Interval in = box_interval(o, d, lo, lo + size, -kTie, tb + kTieT, te - kTieT);
    if (in.entry < in.exit && in.entry < certain) {
      certain = in.entry;
      certain_id = id;
    }
  }
  std::ostringstream why;
  if (!hit.hit) {
    if (hit.point_id != kEmpty) return {false, "a miss with point id " + std::to_string(hit.point_id)};
    if (certain == kInf) return {true, "", false};
    const auto& c = scene.cells[certain_id];
    why << "GPU misses; CPU hits point " << certain_id << " (cell " << c.x << "," << c.y << "," << c.z << ") by t "
        << certain;
    return {false, why.str()};
  }
  if (hit.point_id >= scene.cells.size())
    return {false, "hit point id " + std::to_string(hit.point_id) + " out of range"};
  const auto& c = scene.cells[hit.point_id];
  const glm::dvec3 lo = scene.lo(c);
  const Interval near = box_interval(o, d, lo, lo + size, kTie, tb - kTieT, te + kTieT);
  const double t = check_t ? double(hit.t_hit) : std::max(near.entry, tb);
  if (near.entry <= near.exit && t >= near.entry - kTieT && t <= near.exit + kTieT && t <= certain + kTieT)
    return {true, "", hit.point_id != certain_id};
  why << "GPU hits point " << hit.point_id << " (cell " << c.x << "," << c.y << "," << c.z << ") at t " << t
      << "; the ray is near that cell for t in [" << near.entry << ", " << near.exit << "]";
  if (certain < kInf) {
    const auto& e = scene.cells[certain_id];
    why << "; CPU first certain hit: point " << certain_id << " (cell " << e.x << "," << e.y << "," << e.z << ") by t "
        << certain;
  } else {
    why << "; CPU: no certain hit";
  }
  return {false, why.str()};
}

// The walk itself: a chain of cells, each either a child of the one before (PUSH, from an occupied
// cell) or its face neighbour in the ray's direction at the same or a coarser level (ADVANCE and POP,
// from an empty cell), each touched by the ray at the t the walk gives it, t never decreasing; ending
// in the hit cell, or on a miss where the ray leaves the box or reaches t_end. Face neighbours only:
// where exits tie the walk steps one axis at a time, so no cell is jumped over diagonally.
std::string path_error(const Scene& scene, const TestRay& ray, const TestHit& hit, const std::vector<Visit>& path,
                       bool complete) {
  const glm::dvec3 o(glm::vec3(ray.origin_t_begin));
  const glm::dvec3 d(nudged(glm::vec3(ray.direction_t_end)));
  const double tb = ray.origin_t_begin.w, te = ray.direction_t_end.w;
  std::ostringstream why;
  auto cell_name = [](const Visit& v) {
    return "level " + std::to_string(v.level) + " cell " + std::to_string(v.cell.x) + "," + std::to_string(v.cell.y) +
           "," + std::to_string(v.cell.z);
  };
  if (!path.empty() && path[0].level != 1) return "the walk starts at " + cell_name(path[0]);
  for (std::size_t k = 0; k < path.size(); ++k) {
    const Visit& v = path[k];
    if (v.level < 1 || v.level > scene.level || glm::any(glm::greaterThanEqual(v.cell, glm::u32vec3(1u << v.level))))
      return "visit " + std::to_string(k) + " is " + cell_name(v);
    const glm::dvec3 lo = scene.lo(v.cell, v.level);
    const Interval near = box_interval(o, d, lo, lo + scene.cell_size(v.level), kTie, tb - kTieT, te + kTieT);
    if (!(near.entry <= near.exit && v.t >= near.entry - kTieT && v.t <= near.exit + kTieT)) {
      why << "visit " << k << ", " << cell_name(v) << " at t " << v.t << ", is not on the ray (near it for t in ["
          << near.entry << ", " << near.exit << "])";
      return why.str();
    }
    const bool occupied = scene.is_occupied(v.cell, v.level);
    if (k + 1 == path.size()) {
      if (!complete) break;
      if (hit.hit) {
        if (v.level != scene.level || !occupied || scene.cells[hit.point_id] != v.cell || v.t != hit.t_hit)
          return "the walk ends at " + cell_name(v) + ", not at the hit";
      } else {
        if (occupied) return "the walk gives up in the occupied " + cell_name(v);
        // It stops where the ray leaves the box or reaches t_end, not before.
        const Interval box = box_interval(o, d, glm::dvec3(-1), glm::dvec3(1), 0.0, tb, te);
        if (near.exit < box.exit - kTieT) {
          why << "the walk stops in " << cell_name(v) << ", which the ray leaves at t " << near.exit
              << ", before the box's or the range's end at " << box.exit;
          return why.str();
        }
      }
      break;
    }
    const Visit& next = path[k + 1];
    if (next.t < v.t) return "t decreases after visit " + std::to_string(k);
    if (next.level == v.level + 1) {
      if (next.cell / 2u != v.cell) return "visit " + std::to_string(k + 1) + " is no child of " + cell_name(v);
      if (!occupied) return "the walk descends into the empty " + cell_name(v);
    } else if (next.level <= v.level) {
      if (occupied) return "the walk steps past the occupied " + cell_name(v);
      const std::uint32_t shift = v.level - next.level;
      int stepped = 0;
      for (int a = 0; a < 3; ++a) {
        const std::uint32_t from = v.cell[a], to_lo = next.cell[a] << shift, to_hi = (next.cell[a] + 1) << shift;
        if (from >= to_lo && from < to_hi) continue;  // the same slab on this axis
        if (d[a] > 0 ? to_lo == from + 1 : to_hi == from) {
          ++stepped;
          continue;
        }
        stepped = 99;
      }
      if (stepped != 1)
        return "visit " + std::to_string(k + 1) + ", " + cell_name(next) + ", is no face neighbour ahead of " +
               cell_name(v);
    } else {
      return "visit " + std::to_string(k + 1) + " skips levels below " + cell_name(v);
    }
  }
  return "";
}

std::string describe(const TestRay& r) {
  std::ostringstream out;
  out.precision(9);
  out << "origin (" << r.origin_t_begin.x << ", " << r.origin_t_begin.y << ", " << r.origin_t_begin.z << ") direction ("
      << r.direction_t_end.x << ", " << r.direction_t_end.y << ", " << r.direction_t_end.z << ") t in ["
      << r.origin_t_begin.w << ", " << r.direction_t_end.w << "]";
  if (std::signbit(r.direction_t_end.x) || std::signbit(r.direction_t_end.y) || std::signbit(r.direction_t_end.z))
    out << " (signs " << std::signbit(r.direction_t_end.x) << std::signbit(r.direction_t_end.y)
        << std::signbit(r.direction_t_end.z) << ")";
  return out.str();
}

// ---------------------------------------------------------------------------------------------------
// Ray sets. Coordinates on cell planes are dyadic, so float holds them exactly and a ray "on a face"
// really lies in it.

struct RaySet {
  std::string name;
  std::vector<TestRay> rays;
};

class RayMaker {
 public:
  RayMaker(const Scene& scene, std::uint64_t seed) : scene_(scene), rng_(seed) {}

  std::vector<RaySet> all() {
    return {from_outside(600), axis_aligned_on_planes(600), negative_zero(300), grazing(500), from_inside(500),
            misses(300)};
  }

  RaySet from_outside(int count) {
    RaySet set{"random rays from outside", {}};
    for (int i = 0; i < count; ++i) {
      const glm::vec3 origin = sphere_point() * uniform(1.8f, 3.0f);
      const glm::vec3 target(uniform(-0.95f, 0.95f), uniform(-0.95f, 0.95f), uniform(-0.95f, 0.95f));
      set.rays.push_back(ray(origin, (target - origin) * uniform(1.2f, 2.5f)));
    }
    return set;
  }

  // +-X +-Y +-Z rays whose other two coordinates lie on cell planes (an edge) or one of them does (a
  // face), the zero components +0.0 or -0.0; planes are taken at occupied cells and at the box faces.
  RaySet axis_aligned_on_planes(int count) {
    RaySet set{"axis-aligned rays on cell faces and edges", {}};
    for (int i = 0; i < count; ++i) {
      const int axis = i % 3;
      const float sign = (i / 3) % 2 ? -1.0f : 1.0f;
      glm::vec3 origin = plane_point(), direction(0.0f);
      for (int a = 0; a < 3; ++a)
        if (a != axis) direction[a] = coin() ? -0.0f : 0.0f;
      if (i % 4 == 1) origin[(axis + 1) % 3] = uniform(-1.0f, 1.0f);    // a face, not an edge
      if (i % 16 == 5) origin[(axis + 2) % 3] = coin() ? 1.0f : -1.0f;  // on the box's own face
      origin[axis] = -sign * uniform(1.1f, 2.0f);
      direction[axis] = sign * uniform(2.5f, 4.0f);
      set.rays.push_back(ray(origin, direction));
    }
    return set;
  }

  RaySet negative_zero(int count) {
    RaySet set{"rays with -0.0 components", {}};
    for (int i = 0; i < count; ++i) {
      glm::vec3 origin = i % 2 ? sphere_point() * uniform(1.5f, 2.5f) : inside_point();
      glm::vec3 direction = glm::vec3(uniform(-0.95f, 0.95f), uniform(-0.95f, 0.95f), uniform(-0.95f, 0.95f)) - origin;
      direction[i % 3] = -0.0f;
      if (i % 5 == 0) direction[(i + 1) % 3] = -0.0f;
      if ((i / 3) % 2 == 0) origin[i % 3] = plane_coordinate();  // lying in a cell plane
      if (i % 7 == 0) origin[(i + 2) % 3] = plane_coordinate();
      if (glm::length(direction) == 0.0f) direction[(i + 2) % 3] = 1.0f;
      set.rays.push_back(ray(origin, direction * 2.0f));
    }
    return set;
  }

  // Rays through a vertex or an edge of an occupied cell (exactly: dyadic origin and direction), along
  // diagonals (every exit ties at every vertex), in-plane diagonals and random directions.
  RaySet grazing(int count) {
    RaySet set{"grazing rays through cell vertices and edges", {}};
    for (int i = 0; i < count; ++i) {
      const glm::vec3 point = plane_point();
      glm::vec3 direction;
      switch (i % 4) {
        case 0:
          direction = glm::vec3(sign(), sign(), sign());
          break;
        case 1:
          direction = glm::vec3(sign(), sign(), sign());
          direction[i % 3] = coin() ? -0.0f : 0.0f;
          break;
        default:
          direction = glm::round(sphere_point() * 1024.0f) / 1024.0f;
          if (glm::length(direction) == 0.0f) direction.x = 1.0f;
      }
      direction *= 4.0f;
      // The ray reaches `point` at t = 0.5; origin = point - direction / 2 is exact.
      set.rays.push_back(ray(point - direction * 0.5f, direction));
    }
    return set;
  }

  // Origins inside the box: inside occupied cells, on their vertices, anywhere; with t_begin > 0 too.
  RaySet from_inside(int count) {
    RaySet set{"origins inside the object and inside cells", {}};
    for (int i = 0; i < count; ++i) {
      glm::vec3 origin;
      if (i % 3 == 0 && !scene_.cells.empty()) {
        const glm::dvec3 lo = scene_.lo(scene_.cells[pick(scene_.cells.size())]);
        origin =
            glm::vec3(lo + glm::dvec3(uniform(0.f, 1.f), uniform(0.f, 1.f), uniform(0.f, 1.f)) * scene_.cell_size());
      } else if (i % 3 == 1) {
        origin = plane_point();
      } else {
        origin = inside_point();
      }
      const glm::vec3 direction = sphere_point() * uniform(0.5f, 3.0f);
      const float tb = i % 4 == 3 ? uniform(0.0f, 0.3f) : 0.0f;
      const float te = i % 5 == 4 ? uniform(0.3f, 1.0f) : 1.0f;
      set.rays.push_back(ray(origin, direction, tb, te));
    }
    return set;
  }

  // Rays that pass the box, point away from it, stop before it, or have an empty t range (most miss;
  // the reference decides).
  RaySet misses(int count) {
    RaySet set{"rays that miss", {}};
    for (int i = 0; i < count; ++i) {
      const glm::vec3 origin = sphere_point() * uniform(1.8f, 3.0f);
      switch (i % 4) {
        case 0:  // away from the box
          set.rays.push_back(ray(origin, origin * uniform(0.5f, 2.0f)));
          break;
        case 1: {  // towards a point beside the box, outside its bounding sphere (may still clip a corner)
          glm::vec3 across = glm::cross(origin, sphere_point());
          if (glm::length(across) < 1e-3f) across = glm::cross(origin, glm::vec3(0, 0, 1));
          const glm::vec3 beside = glm::normalize(across) * uniform(1.75f, 2.5f);
          set.rays.push_back(ray(origin, (beside - origin) * 0.9f));
          break;
        }
        case 2:  // stops before reaching anything
          set.rays.push_back(ray(origin, -origin * 0.1f));
          break;
        default:  // empty range
          set.rays.push_back(ray(origin, -origin * 2.0f, 0.6f, 0.4f));
      }
    }
    return set;
  }

 private:
  float uniform(float a, float b) { return std::uniform_real_distribution<float>(a, b)(rng_); }
  bool coin() { return rng_() & 1; }
  float sign() { return coin() ? -1.0f : 1.0f; }
  std::size_t pick(std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_); }
  glm::vec3 sphere_point() {
    for (;;) {
      const glm::vec3 p(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
      if (glm::length(p) > 0.1f && glm::length(p) <= 1.0f) return glm::normalize(p);
    }
  }
  glm::vec3 inside_point() { return {uniform(-0.99f, 0.99f), uniform(-0.99f, 0.99f), uniform(-0.99f, 0.99f)}; }
  // A plane of the level's grid, box faces included.
  float plane_coordinate() {
    const std::uint32_t n = 1u << scene_.level;
    return float(double(pick(n + 1)) * scene_.cell_size() - 1.0);
  }
  // A vertex of an occupied cell (a random grid vertex for an empty level).
  glm::vec3 plane_point() {
    if (scene_.cells.empty()) return {plane_coordinate(), plane_coordinate(), plane_coordinate()};
    const glm::u32vec3 c = scene_.cells[pick(scene_.cells.size())] + glm::u32vec3(pick(2), pick(2), pick(2));
    return glm::vec3(scene_.lo(c));
  }
  static TestRay ray(glm::vec3 origin, glm::vec3 direction, float tb = 0.0f, float te = 1.0f) {
    return {glm::vec4(origin, tb), glm::vec4(direction, te)};
  }

  const Scene& scene_;
  std::mt19937_64 rng_;
};

struct Totals {
  std::uint64_t rays = 0, hits = 0, steps = 0, max_steps = 0;
  std::string ties;  // per set: rays answered by a tied cell rather than the reference's own
};

// Runs every ray set against the scene and reports disagreements (the first few of each set in full).
Totals check_ray_sets(const GpuSvo& svo, const Scene& scene, std::uint64_t seed) {
  Totals totals;
  RayMaker maker(scene, seed);
  for (const RaySet& set : maker.all()) {
    const Traced traced = trace(svo, set.rays, kVisitCapacity);
    const auto& hits = traced.hits;
    int failures = 0, ties = 0;
    for (std::size_t i = 0; i < set.rays.size(); ++i) {
      Verdict v = judge(scene, set.rays[i], hits[i]);
      ties += v.tie;
      printf("TIE %s: %s gpu %u t %g\n", set.name.c_str(), describe(set.rays[i]).c_str(), hits[i].point_id,
             hits[i].t_hit);
      if (v.ok && scene.level > 0) {
        v.why = path_error(scene, set.rays[i], hits[i], traced.paths[i], hits[i].steps <= kVisitCapacity);
        v.ok = v.why.empty();
      }
      if (!v.ok && ++failures <= 5)
        ADD_FAILURE() << "level " << scene.level << ", " << set.name << ", ray " << i << ": " << describe(set.rays[i])
                      << ": " << v.why;
      totals.hits += hits[i].hit;
      totals.steps += hits[i].steps;
      totals.max_steps = std::max<std::uint64_t>(totals.max_steps, hits[i].steps);
    }
    totals.rays += set.rays.size();
    totals.ties += ' ';
    totals.ties += std::to_string(ties);
    EXPECT_EQ(failures, 0) << "level " << scene.level << ", " << set.name << ": " << failures << " of "
                           << set.rays.size() << " rays disagree";
  }
  return totals;
}

void check_package(const std::filesystem::path& path, std::uint32_t level, std::uint64_t seed) {
  const PackageReader reader(path);
  const GpuSvo svo(reader, level);
  const Scene scene = scene_of(reader, level);
  ASSERT_EQ(svo.leaf_count(), scene.cells.size());
  const Totals t = check_ray_sets(svo, scene, seed);
  std::printf("  level %u: %zu cells, %llu rays, %llu hit, %.1f steps a ray (max %llu), ties by set:%s\n", level,
              scene.cells.size(), (unsigned long long)t.rays, (unsigned long long)t.hits,
              double(t.steps) / double(t.rays), (unsigned long long)t.max_steps, t.ties.c_str());
}

struct Packages {
  std::filesystem::path sphere, torus;
};

const Packages& packages() {
  static const Packages p = [] {
    // One folder per process: ctest runs these tests in parallel processes, each writing its own packages.
    const auto dir =
        std::filesystem::temp_directory_path() / "vxp-tests" / ("SvoTraversal.packages-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    Packages out{dir / "sphere.vxp", dir / "torus.vxp"};
    write_octree_package(out.sphere, voxels_where(kFinest, sphere_shell), kFinest);
    write_octree_package(out.torus, voxels_where(kFinest, solid_torus), kFinest);
    return out;
  }();
  return p;
}

void expect_bad_input(const std::filesystem::path& path, std::uint32_t level, const std::string& where,
                      const std::string& what) {
  GlContext context;
  try {
    GpuSvo svo(PackageReader(path), level);
    FAIL() << "no error for level " << level;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_input) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.filename().string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

// A package with hand-made masks (and, where given, a point count for lod_points[level]).
void write_masks_package(const std::filesystem::path& path, const std::vector<std::vector<std::uint8_t>>& levels,
                         std::uint64_t points_at_last = 0, bool with_points = false) {
  PackageWriter writer(path);
  Metadata metadata;
  metadata.grid.finest_level = static_cast<std::uint32_t>(levels.size());
  metadata.grid.voxel_size = 1;
  write_metadata(writer, metadata);
  for (std::uint32_t l = 0; l < levels.size(); ++l)
    writer.add(pkg::SectionKind::svo_nodes, l, std::as_bytes(std::span(levels[l])), {.item_count = levels[l].size()});
  if (with_points) {
    std::vector<PointRecord> records(points_at_last);
    for (std::size_t i = 0; i < records.size(); ++i) records[i] = encode_point(Point{});
    writer.add(pkg::SectionKind::lod_points, static_cast<std::uint32_t>(levels.size()),
               std::as_bytes(std::span(records)), {.item_count = records.size()});
  }
  writer.commit();
}

}  // namespace

// ---------------------------------------------------------------------------------------------------

TEST(GpuSvo, TheNodeBufferLeadsFromTheRootToEveryPointOfTheLevel) {
  GlContext context;
  const PackageReader reader(packages().torus);
  for (std::uint32_t level = 0; level <= kFinest; ++level) {
    const GpuSvo svo(reader, level);
    const auto cells = level_cells(reader, level);
    std::uint64_t nodes_above = 0;
    for (std::uint32_t l = 0; l < level; ++l) nodes_above += level_cells(reader, l).size();
    EXPECT_EQ(svo.level(), level);
    EXPECT_EQ(svo.node_count(), nodes_above);
    EXPECT_EQ(svo.leaf_count(), cells.size());
    EXPECT_EQ(svo.gpu_bytes(), std::max<std::uint64_t>(nodes_above, 1) * 8);
    const auto nodes = svo.download_nodes();
    if (level == 0) {
      EXPECT_EQ(nodes, (std::vector<glm::uvec2>{{1, 0}}));
      continue;
    }
    // Walk every path on the CPU through the downloaded buffer: each leaf reached is a point id whose
    // record is that very cell, and every point is reached once.
    std::vector<int> seen(cells.size(), 0);
    std::function<void(std::uint32_t, std::uint32_t, glm::u32vec3)> walk = [&](std::uint32_t node, std::uint32_t l,
                                                                               glm::u32vec3 cell) {
      const glm::uvec2 entry = nodes.at(node);
      ASSERT_NE(entry.x, 0u);
      for (std::uint32_t c = 0; c < 8; ++c) {
        if (!(entry.x & (1u << c))) continue;
        const std::uint32_t index = entry.y + std::popcount(entry.x & ((1u << c) - 1));
        const glm::u32vec3 child = cell * 2u + glm::u32vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1);
        if (l + 1 == level) {
          ASSERT_LT(index, cells.size());
          EXPECT_EQ(cells[index], child) << "point " << index << " of level " << level;
          ++seen[index];
        } else {
          walk(index, l + 1, child);
        }
      }
    };
    walk(0, 0, glm::u32vec3(0));
    EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), std::ptrdiff_t(cells.size())) << "level " << level;
  }
}

TEST(GpuSvo, AMissingLevelIsBadInput) {
  expect_bad_input(packages().sphere, kFinest + 1, "svo_nodes[7]", "no such level");
}

TEST(GpuSvo, AMaskCountThatDisagreesWithTheParentsPopcountsIsBadInput) {
  const auto dir = test::scratch_dir();
  write_masks_package(dir / "short.vxp", {{0x03}, {0x01}});  // the root announces 2 children, 1 is stored
  expect_bad_input(dir / "short.vxp", 2, "svo_nodes[1]", "svo_nodes[0]'s child masks give 2");
  write_masks_package(dir / "two_roots.vxp", {{0x01, 0x01}});
  expect_bad_input(dir / "two_roots.vxp", 1, "svo_nodes[0]", "at most 1");
  write_masks_package(dir / "childless.vxp", {{0x03}, {0x01, 0x00}});
  expect_bad_input(dir / "childless.vxp", 2, "svo_nodes[1]", "node 1 has no children");
  write_masks_package(dir / "points.vxp", {{0x03}, {0x01, 0x81}}, 2, true);
  expect_bad_input(dir / "points.vxp", 2, "lod_points[2]", "2 points where svo_nodes[1]'s child masks give 3");
  // The same package is fine one level up, where lod_points is not there to disagree.
  GlContext context;
  EXPECT_EQ(GpuSvo(PackageReader(dir / "points.vxp"), 1).leaf_count(), 2u);
}

TEST(GpuSvo, ALevelAboveTheStackIsBadInput) {
  expect_bad_input(packages().sphere, GpuSvo::kMaxLevel + 1, "svo_nodes[17]", "levels up to 16");
}

TEST(SvoTraversal, SphereShellLevels4To7AgreeWithBruteForce) {
  GlContext context;
  for (std::uint32_t level = 4; level <= 7; ++level) check_package(packages().sphere, level, 100 + level);
}

TEST(SvoTraversal, SolidTorusLevels4To7AgreeWithBruteForce) {
  GlContext context;
  for (std::uint32_t level = 4; level <= 7; ++level) check_package(packages().torus, level, 200 + level);
}

TEST(SvoTraversal, LevelZeroIsOneLeafCell) {
  GlContext context;
  check_package(packages().sphere, 0, 300);
  check_package(packages().torus, 1, 301);
}

TEST(SvoTraversal, AnEmptyObjectAndASingleVoxel) {
  const auto dir = test::scratch_dir();
  write_octree_package(dir / "empty.vxp", {}, 5);
  const std::vector<FinestVoxel> one = {FinestVoxel{.cell = {19, 7, 30}}};
  write_octree_package(dir / "one.vxp", one, 5);
  GlContext context;
  for (std::uint32_t level : {0u, 3u, 5u}) {
    check_package(dir / "empty.vxp", level, 400 + level);
    check_package(dir / "one.vxp", level, 500 + level);
  }
  EXPECT_EQ(GpuSvo(PackageReader(dir / "empty.vxp"), 5).node_count(), 0u);
}

TEST(SvoTraversal, AnOriginInsideALeafHitsItAtTBegin) {
  GlContext context;
  const PackageReader reader(packages().torus);
  for (std::uint32_t level : {3u, 6u}) {
    const GpuSvo svo(reader, level);
    const Scene scene = scene_of(reader, level);
    std::mt19937_64 rng(level);
    std::uniform_real_distribution<float> unit(0.05f, 0.95f), dir(-1.0f, 1.0f);
    std::vector<TestRay> rays;
    for (const auto& c : scene.cells) {
      const glm::dvec3 p = scene.lo(c) + glm::dvec3(unit(rng), unit(rng), unit(rng)) * scene.cell_size();
      const float tb = rays.size() % 2 ? 0.25f : 0.0f;
      const glm::vec3 d(dir(rng), dir(rng), dir(rng));
      rays.push_back({glm::vec4(glm::vec3(p) - d * tb, tb), glm::vec4(d, 1.0f)});
    }
    const auto hits = trace(svo, rays).hits;
    for (std::uint32_t id = 0; id < rays.size(); ++id) {
      ASSERT_TRUE(hits[id].hit) << "point " << id;
      // The position at t_begin is computed in float, so it may round into a neighbour only if that
      // is within the 5% margin: never.
      EXPECT_EQ(hits[id].point_id, id) << describe(rays[id]);
      EXPECT_EQ(hits[id].t_hit, rays[id].origin_t_begin.w) << describe(rays[id]);
    }
  }
}

// raytrace.comp over a 64x64 image: each pixel's slot holds the id the CPU reference accepts, every
// pixel whose ray surely hits is filled and every pixel whose ray passes no cell is empty; the stats
// count the filled pixels and carry the step sum into its high word.
TEST(SvoTraversal, RaytraceFillsThePixelsTheReferenceHits) {
  GlContext context;
  const PackageReader reader(packages().torus);
  const std::uint32_t level = 6;
  const GpuSvo svo(reader, level);
  const Scene scene = scene_of(reader, level);
  const int size = 64;

  const glm::dvec3 eye(2.1, -1.7, 1.3);
  const glm::dmat4 view = glm::lookAt(eye, glm::dvec3(0.05, 0.0, -0.05), glm::dvec3(0, 0, 1));
  const double far_plane = 8.0, tan_half = std::tan(glm::radians(38.0) / 2);  // aspect 1
  const glm::mat3 view_to_normalized(glm::inverse(glm::dmat3(view)));

  const ShaderProgram program({"raytrace.comp"});
  svo.bind(program);
  glProgramUniformMatrix3fv(program.id(), program.uniform("view_to_normalized"), 1, GL_FALSE,
                            &view_to_normalized[0][0]);
  glProgramUniform2f(program.id(), program.uniform("frustum_tan"), float(tan_half), float(tan_half));
  glProgramUniform1f(program.id(), program.uniform("far_plane"), float(far_plane));
  glProgramUniform3f(program.id(), program.uniform("camera_normalized"), float(eye.x), float(eye.y), float(eye.z));
  glProgramUniform2i(program.id(), program.uniform("viewport_size"), size, size);
  // The whole image: the renderer narrows this to the object's screen rectangle, this test does not.
  glProgramUniform4i(program.id(), program.uniform("pixel_rect"), 0, 0, size, size);
  glProgramUniform1i(program.id(), program.uniform("count_steps"), 1);
  GLuint buffers[2];
  glCreateBuffers(2, buffers);
  glNamedBufferStorage(buffers[0], size * size * 16, nullptr, GL_DYNAMIC_STORAGE_BIT);  // a slot (uvec4) a pixel
  glNamedBufferStorage(buffers[1], 32, nullptr, GL_DYNAMIC_STORAGE_BIT);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, buffers[0]);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, buffers[1]);
  program.use();

  // march_stats.glsl: filled, marched, steps (low, high), max.
  using Stats = std::array<std::uint32_t, 8>;
  auto run = [&](std::uint32_t steps_lo_before) {
    const std::vector<std::uint32_t> poison(size * size * 4, 0xDEADBEEFu);
    glNamedBufferSubData(buffers[0], 0, size * size * 16, poison.data());
    const Stats stats = {0, 0, steps_lo_before, 0, 0, 0, 0, 0};
    glNamedBufferSubData(buffers[1], 0, 32, stats.data());
    glDispatchCompute(size / 8, size / 8, 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    std::vector<glm::uvec4> slots(size * size);
    glGetNamedBufferSubData(buffers[0], 0, size * size * 16, slots.data());
    Stats out{};
    glGetNamedBufferSubData(buffers[1], 0, 32, out.data());
    check_gl("raytrace dispatch");
    return std::make_pair(slots, out);
  };

  const auto [slots, stats] = run(0);
  int filled = 0, ambiguous = 0, failures = 0, wrong_cells = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      // pixel_ray, in double from the float matrix the shader gets.
      const glm::dvec2 ndc = (glm::dvec2(x, y) + 0.5) / double(size) * 2.0 - 1.0;
      const glm::dvec3 direction = glm::dmat3(view_to_normalized) *
                                   (glm::dvec3(ndc * glm::dvec2(float(tan_half)), -1.0) * double(float(far_plane)));
      const TestRay ray{glm::vec4(glm::vec3(eye), 0.0f), glm::vec4(glm::vec3(direction), 1.0f)};
      const glm::uvec4 slot = slots[y * size + x];
      ASSERT_NE(slot.x, 0xDEADBEEFu) << "pixel " << x << "," << y << " not written";
      const TestHit hit{slot.x != kEmpty, slot.x, 0.0f, 0};
      const Verdict v = judge(scene, ray, hit, false);
      if (!v.ok && ++failures <= 5) ADD_FAILURE() << "pixel " << x << "," << y << ": " << v.why;
      // The slot's cell is its point's (ssbvb_slot.glsl: x | y << 16, z).
      if (hit.hit) wrong_cells += glm::uvec3(slot.z & 0xFFFFu, slot.z >> 16, slot.w) != scene.cells.at(slot.x);
      // Pixels whose hit depends on rounding (either answer accepted).
      const Verdict other = judge(scene, ray, TestHit{0, kEmpty, 0.0f, 0}, false);
      if (hit.hit && other.ok) ++ambiguous;
      filled += hit.hit;
    }
  EXPECT_EQ(wrong_cells, 0);
  EXPECT_EQ(failures, 0);
  EXPECT_GT(filled, size * size / 10);
  EXPECT_LT(filled, size * size);
  EXPECT_LE(ambiguous, size * size / 100) << "pixels that would also be accepted empty";
  EXPECT_EQ(stats[0], std::uint32_t(filled));
  EXPECT_GE(stats[1], stats[0]) << "every hit was marched";
  EXPECT_LT(stats[1], std::uint32_t(size * size)) << "the rays that miss the grid take no step";
  EXPECT_EQ(stats[3], 0u);
  EXPECT_GT(stats[2], stats[1]);
  EXPECT_GT(stats[4], 0u);
  EXPECT_LE(std::uint64_t(stats[2]), std::uint64_t(stats[4]) * stats[1]);
  std::printf("  %d of %d pixels filled, %u marched, %.1f steps a marched pixel, max %u\n", filled, size * size,
              stats[1], double(stats[2]) / stats[1], stats[4]);

  // The same frame with the low word 5 short of wrapping: the sum carries into the high word.
  const auto [slots2, stats2] = run(0xFFFFFFFBu);
  EXPECT_EQ(slots2, slots);
  EXPECT_EQ(stats2[0], stats[0]);
  EXPECT_EQ(stats2[4], stats[4]);
  EXPECT_EQ((std::uint64_t(stats2[3]) << 32) | stats2[2], 0xFFFFFFFBull + stats[2]);

  // count_steps off: the slots alone, the stats untouched.
  glProgramUniform1i(program.id(), program.uniform("count_steps"), 0);
  const auto [slots3, stats3] = run(7);
  EXPECT_EQ(slots3, slots);
  EXPECT_EQ(stats3, (Stats{0, 0, 7, 0, 0, 0, 0, 0}));
  glDeleteBuffers(2, buffers);
}
