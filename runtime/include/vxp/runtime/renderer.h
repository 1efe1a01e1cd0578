// The SSBVB renderer (paper sections 3-5) and the modes that keep its comparison honest, all through the
// same G-buffer and the same shading:
//   ssbvb     proxy pre-pass -> filter (ray-march the lookup table, first hit per pixel into the SSBVB)
//             -> billboards (geometry shader) into the G-buffer             [paper 4.2.2, 5.1, 5.2]
//   points    every point of the level as a billboard, no filtering          [paper Table 1]
//   raytrace  a full-screen traversal of the package's octree per pixel, no proxy [Laine & Karras 2010]
//   mesh      the scene's triangle objects only (the reference errors are measured against)
// then smoothing of voxel normals (3x3 Gaussian, Eq. 1, stencil-limited to voxel pixels) and deferred
// shading. Triangle objects (MeshObject) are drawn in every mode, marked so smoothing leaves them alone.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "vxp/runtime/camera.h"
#include "vxp/runtime/gpu_lookup_table.h"
#include "vxp/runtime/level_streamer.h"

namespace vxp {

class VoxelObject;
class MeshObject;
class PassTimer;
class ProgramCache;
struct FrameTargets;

enum class RenderMode { ssbvb, points, raytrace, mesh };
// How billboards are drawn (paper 3.2): the paper's geometry shader, point sprites, quads pulled by the vertex
// shader, or (ssbvb only) by their slots: a billboard writes exactly the pixels whose SSBVB slot holds its voxel,
// so one fragment per such pixel over the layer's rectangles gives the same G-buffer. `automatic` picks per
// driver what was measured fastest there (docs/BENCHMARKS.md, "Billboards").
enum class BillboardsVia { automatic, geometry_shader, sprites, pulled, slots };
const char* to_string(RenderMode mode);
const char* to_string(BillboardsVia via);
// "auto", "gs", "sprites", "pull" or "slots"; throws vxp::Error (usage) naming the text otherwise.
BillboardsVia parse_billboards_via(const std::string& text);
// Throws vxp::Error (usage) for anything but ssbvb, points, raytrace, mesh.
RenderMode parse_render_mode(const std::string& text);

constexpr int kMaxImageSize = 16384;  // pixels along either side

// Towards the light, view space (normalized on use); colour linear.
struct DirectionalLight {
  glm::vec3 direction;
  glm::vec3 colour;
};
constexpr std::size_t kMaxLights = 4;  // deferred_shading.frag's arrays

struct RenderSettings {
  int width = 1280;
  int height = 720;
  RenderMode mode = RenderMode::ssbvb;
  int lod = -1;  // level to draw; -1: the level whose cells project to about a pixel at the object's nearest point
  LookupBackend lookup = LookupBackend::automatic;
  // ssbvb: draw a billboard per distinct voxel of the filled slots (the filter appends each once; one
  // indirect draw) rather than a point per pixel that the geometry shader drops when empty (the paper's
  // W x H draw, which draws a voxel found by k pixels k times). Same G-buffer either way.
  bool draw_filled_slots_only = true;
  BillboardsVia billboards_via = BillboardsVia::automatic;
  bool smoothing = true;
  float smooth_max = 2.0f;           // MaxI of Eq. 1: the tap spacing for the nearest objects, pixels
  float smooth_min_distance = 0.0f;  // MinDist of Eq. 1, in bounding radii of the object
  // `points` mode: billboards whose normal faces away further than this (cosine) are dropped. SSBVB slots are
  // never dropped as back-facing: each holds a voxel the filter found visible.
  float backface_cos = -0.3f;
  bool blinn_phong = true;                                                          // false: Lambert only
  std::vector<DirectionalLight> lights{{{-0.4f, 0.6f, 0.7f}, {1.0f, 1.0f, 1.0f}}};  // at most kMaxLights
  float ambient = 0.2f;
  glm::vec3 background{0.0f, 0.0f, 0.0f};  // sRGB in [0,1]; PNG alpha is 0 there
  // Instances whose bounding sphere projects to a smaller diameter (pixels) are skipped; 0 draws all.
  float skip_below_pixels = 0.0f;
  // ssbvb: an instance whose screen rectangle holds fewer pixels than this times its proxy's triangles draws the
  // proxy's bounding box (12 triangles) in the pre-pass instead. Both enclose every voxel, so the frame is the
  // same but for coarse levels' cubes at the silhouette, which the box may let a ray reach; a far instance's
  // proxy has more triangles than pixels, and rasterizing them costs more than the march they save (the
  // 4096-bunny grid: 2000 triangles each, about 900 pixels). 0: always the proxy.
  float box_proxy_pixels_per_triangle = 1.0f;
  // ssbvb: each instance's pre-pass draws the proxy of the level it draws (the level's own, which keeps its rays a
  // few cells from that level's voxels), or, off, the whole object's single proxy for every level (a 2.0
  // package's only one; kept to measure what the levels' own save).
  bool per_level_proxy = true;
  // Every voxel mode: a ray sees a voxel only where it passes within this many cells of the voxel's surface plane
  // inside its cube (surface_slab.glsl; the filter and the ray tracer march on past a cube whose slab the ray
  // misses), so the silhouette and depth follow the surface, not the cubes. 0: the whole cube (as a level
  // without surface offsets, and levels 0 and 1, are always drawn: kSurfaceSlabMinLevel). The default is the
  // thinnest that opened no hole in the measurements of docs/BENCHMARKS.md, "Surface slabs".
  float surface_slab_cells = 0.15f;
  // The proxy pre-pass tests each instance against the depth of what was drawn before it (instances are drawn
  // nearest first): hidden proxy pixels start no march. Off only to measure what it saves.
  bool occlusion_culling = true;
  // Batch the instances' passes (ssbvb, points): ssbvb runs one proxy pre-pass, one filter dispatch and one
  // billboard draw per package and level for each layer of instances whose screen rectangles do not overlap
  // (runtime/src/frame_plan.h), points one instanced draw per package and level. The same frame and counters
  // as one set of passes per instance (false: every instance a layer and a group of its own, the reference, and
  // what the per-instance cost was). The ssbvb W x H draw (draw_filled_slots_only = false) and raytrace are
  // drawn an instance at a time either way.
  bool batch_instances = true;
  // Streaming (level_streamer.h; ssbvb and points modes): a GPU memory budget for points and lookup tables,
  // and the bytes uploaded per frame. 0: every level a frame needs is uploaded when first needed and kept.
  std::uint64_t gpu_budget_bytes = 0;
  std::uint64_t upload_bytes_per_frame = 64ull << 20;
  bool wait_for_decodes = false;  // see LevelStreamer: frame counts to convergence independent of timing
  bool stats = false;             // GPU timer queries and counters (costs a little; off for timing runs)
  // stats: time each pass on the CPU, waiting for the GPU (glFinish) before and after it, instead of with
  // timestamp queries. llvmpipe runs a draw when its scene is flushed, not where the query sits, so its
  // timestamps do not split a frame into passes; this does, at the cost of the overlap it takes away.
  bool finish_timed_passes = false;
};

// One placement of a voxel object. Instances of one object share its GPU data (points, lookup tables,
// proxy); each has its own transform, object id and tint.
struct VoxelInstance {
  VoxelInstance(VoxelObject* object_ = nullptr) : object(object_) {}  // NOLINT: a bare object is one instance
  VoxelObject* object;                                                // uploads happen on first use, so not const
  glm::dmat4 transform{1};           // applied after the object's own placement (world -> world)
  std::uint32_t id = 0;              // the scene's object id, written to the G-buffer's object-id target
  glm::vec3 tint{1.0f, 1.0f, 1.0f};  // multiplies the albedo, linear

  glm::dmat4 model() const;  // normalized object space [-1,1]^3 -> world
  Sphere source_bounds() const;
  Sphere grid_bounds() const;
  double cell_size_world(std::uint32_t level) const;
};

struct Scene {
  std::vector<VoxelInstance> voxels;
  std::vector<const MeshObject*> meshes;  // mesh i has object id mesh_id_base + i
  std::uint32_t mesh_id_base = 0x80000000u;
};

constexpr std::uint32_t kNoObject = 0xFFFFFFFFu;

struct FrameStats {
  std::vector<std::pair<std::string, double>> gpu_ms;  // per pass, summed over instances, in order (stats only)
  double gpu_total_ms = 0;
  double cpu_ms = 0;  // render() wall time, including the wait for the GPU
  int level = -1;     // drawn level of the nearest drawn voxel instance, -1 when none was drawn
  // Voxel instances: outside the view frustum (no GPU work at all), smaller on screen than
  // settings.skip_below_pixels (none either), drawn, and drawn but found hidden behind what was drawn
  // before them (the proxy pre-pass passed no fragment, so the filter found nothing and no billboard).
  int instances_culled = 0;
  int instances_skipped = 0;
  int instances_drawn = 0;
  int instances_occluded = 0;
  int instances_box_proxy = 0;  // drawn instances whose pre-pass drew the proxy's box (box_proxy_pixels_per_triangle)
  std::map<std::uint32_t, int> instances_per_level;  // drawn instances by level
  std::uint64_t filter_pixels = 0;                   // pixels the filter (or ray tracer) dispatched over
  // The passes' batches (frame_plan.h): ssbvb layers of non-overlapping instances, and the groups (package and
  // level) drawn with one filter dispatch and one billboard draw each (points: one draw each).
  int batch_layers = 0;
  int batch_groups = 0;
  std::uint64_t slots_filled = 0;    // SSBVB slots (or ray tracer pixels) with a voxel
  std::uint64_t marched_pixels = 0;  // pixels whose march (or traversal) took a step, hits and misses
  double mean_steps = 0;             // march / traversal loop steps per marched pixel
  std::uint32_t max_steps = 0;
  std::uint64_t billboards = 0;                    // quads the geometry shader emitted
  std::uint64_t pages_resident = 0;                // of the lookup tables drawn this frame, each once
  std::map<std::string, std::uint64_t> gpu_bytes;  // by resource, including the renderer's own targets
  bool streaming = false;                          // settings.gpu_budget_bytes > 0: `stream` is filled
  StreamingStats stream;
};

// The frame read back, row 0 at the top (image order).
struct FrameImages {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> colour;      // RGBA8, sRGB, alpha 0 where nothing was drawn
  std::vector<float> depth;              // linear view depth (distance along the view axis), 0 where nothing
  std::vector<float> normal;             // xyz per pixel, view space, after smoothing
  std::vector<float> albedo;             // linear RGB per pixel
  std::vector<std::uint8_t> coverage;    // 0 nothing, 1 triangle, 2 voxel
  std::vector<std::uint32_t> object_id;  // the instance's (or mesh's) id, kNoObject where nothing
  std::size_t pixels() const { return std::size_t(width) * height; }
};

class Renderer {
 public:
  // Allocates the targets (each pass builds its programs the first time it runs); needs a current GL 4.5 context
  // (GlContext). Throws vxp::Error (usage) for a size outside 1..kMaxImageSize, or a GPU budget in the raytrace
  // mode.
  explicit Renderer(const RenderSettings& settings);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const RenderSettings& settings() const { return settings_; }
  RenderSettings& settings() { return settings_; }  // change between frames (not the size)

  // Renders one frame and waits for it. Throws vxp::Error (bad_input for a package lacking what the mode
  // needs, environment for GL).
  FrameStats render(const Scene& scene, const Camera& camera);
  FrameImages read_back() const;

  // The level `render` draws `instance` at from `camera`: settings().lod if set (it must be stored), else the
  // level whose cells are at most a pixel wide at the instance's nearest point, limited to the stored levels.
  std::uint32_t choose_level(const VoxelInstance& instance, const Camera& camera) const;

 private:
  // The streamer of this frame (settings.gpu_budget_bytes > 0, a voxel mode), begun; null without streaming.
  LevelStreamer* begin_streaming();

  RenderSettings settings_;
  std::unique_ptr<FrameTargets> targets_;
  std::unique_ptr<PassTimer> timer_;
  std::unique_ptr<ProgramCache> programs_;
  std::unique_ptr<LevelStreamer> streamer_;  // settings.gpu_budget_bytes > 0
};

}  // namespace vxp
