// One frame, as a list of named steps: plan it on the CPU (frame_plan.h), then run the passes the mode needs
// (runtime/src/passes/, one file per pass and shader), then the screen-space passes every mode shares.
#include "vxp/runtime/renderer.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <chrono>

#include "frame_plan.h"
#include "frame_targets.h"
#include "gpu_contracts.h"
#include "instance_table.h"
#include "named_values.h"
#include "pass_timer.h"
#include "passes/billboards.h"
#include "passes/deferred_shading.h"
#include "passes/mesh_pass.h"
#include "passes/normal_smoothing.h"
#include "passes/proxy_prepass.h"
#include "passes/ssbvb_filter.h"
#include "passes/svo_raytrace.h"
#include "program_cache.h"
#include "vxp/formats/error.h"
#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/mesh_object.h"
#include "vxp/runtime/voxel_object.h"

namespace vxp {

namespace {
constexpr NameTable<RenderMode, 4> kModeNames{{{RenderMode::ssbvb, "ssbvb"},
                                               {RenderMode::points, "points"},
                                               {RenderMode::raytrace, "raytrace"},
                                               {RenderMode::mesh, "mesh"}}};

constexpr NameTable<BillboardsVia, 5> kBillboardNames{{{BillboardsVia::automatic, "auto"},
                                                       {BillboardsVia::geometry_shader, "gs"},
                                                       {BillboardsVia::sprites, "sprites"},
                                                       {BillboardsVia::pulled, "pull"},
                                                       {BillboardsVia::slots, "slots"}}};
}  // namespace

const char* to_string(RenderMode mode) { return name_of(kModeNames, mode); }
RenderMode parse_render_mode(const std::string& text) { return parse_named(kModeNames, text, "render mode"); }
const char* to_string(BillboardsVia via) { return name_of(kBillboardNames, via); }
BillboardsVia parse_billboards_via(const std::string& text) {
  return parse_named(kBillboardNames, text, "billboard method");
}

Renderer::Renderer(const RenderSettings& settings) : settings_(settings) {
  if (settings.width < 1 || settings.height < 1 || settings.width > kMaxImageSize || settings.height > kMaxImageSize)
    throw Error(ErrorKind::usage, "image size " + std::to_string(settings.width) + "x" +
                                      std::to_string(settings.height) + ": width and height must be 1.." +
                                      std::to_string(kMaxImageSize));
  if (settings.gpu_budget_bytes > 0 && settings.mode == RenderMode::raytrace)
    throw Error(ErrorKind::usage, "a GPU budget streams the ssbvb and points modes (raytrace reads the octree)");
  targets_ = std::make_unique<FrameTargets>(settings.width, settings.height);
  timer_ = std::make_unique<PassTimer>();
  programs_ = std::make_unique<ProgramCache>();
}

Renderer::~Renderer() = default;

std::uint32_t Renderer::choose_level(const VoxelInstance& instance, const Camera& camera) const {
  return vxp::choose_level(instance, camera, settings_);
}

FrameImages Renderer::read_back() const { return targets_->read(); }

namespace {

// The counters the passes add to (march_stats.glsl, billboards emitted), zeroed.
void clear_counters(const FrameContext& frame) {
  if (!frame.settings.stats) return;
  const std::uint32_t zero = 0;
  glClearNamedBufferData(frame.targets.march_stats, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
  glClearNamedBufferData(frame.targets.billboard_stats, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
}

void clear_gbuffer(const FrameContext& frame) {
  const FrameTargets& t = frame.targets;
  glViewport(0, 0, t.width, t.height);
  frame.timer.begin("clear");
  const float zero4[4] = {0, 0, 0, 0};
  for (int i = 0; i < 3; ++i) glClearNamedFramebufferfv(t.gbuffer_fbo, GL_COLOR, i, zero4);
  const GLuint no_object[4] = {kNoObject, 0, 0, 0};
  glClearNamedFramebufferuiv(t.gbuffer_fbo, GL_COLOR, 3, no_object);
  glClearNamedFramebufferfv(t.gbuffer_fbo, GL_COLOR, 4, zero4);
  const GLuint no_material[4] = {NO_MATERIAL, 0, 0, 0};
  glClearNamedFramebufferuiv(t.gbuffer_fbo, GL_COLOR, 5, no_material);
  // Nothing drawn yet: the smoothing and shading passes run only on the tiles the G-buffer passes mark.
  const std::uint32_t zero = 0;
  glClearNamedBufferData(t.drawn_tiles, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_PROXY_TILES, t.proxy_tiles);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_HIT_TILES, t.hit_tiles);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_DRAWN_TILES, t.drawn_tiles);
  glClearNamedFramebufferfi(t.gbuffer_fbo, GL_DEPTH_STENCIL, 0, 0.0f, 0);  // reversed Z: 0 is infinitely far
  frame.timer.end();
}

// Reversed-Z depth (camera.h projection_matrix): NDC z in [0, 1], nearer is greater; the stencil marks what drew.
void begin_frame_state() {
  glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_GREATER);
  glDepthMask(GL_TRUE);
  glDisable(GL_CULL_FACE);
  glEnable(GL_STENCIL_TEST);
  glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
  glStencilMask(0xFF);
}

// GL's default depth convention back for whatever else draws in this context (an engine embedding us).
void end_frame_state() { glClipControl(GL_LOWER_LEFT, GL_NEGATIVE_ONE_TO_ONE); }

// What the plan counted (FrameStats).
void count_plan(const FramePlan& plan, RenderMode mode, FrameStats& stats) {
  stats.instances_culled = plan.instances_culled;
  stats.instances_skipped = plan.instances_skipped;
  stats.instances_drawn = static_cast<int>(plan.instances.size());
  stats.instances_box_proxy = plan.instances_box_proxy;
  stats.instances_per_level = plan.instances_per_level;
  stats.level = plan.nearest_level;
  // The passes' batches: ssbvb layers and groups (one filter dispatch and one billboard draw each), points draws.
  if (mode == RenderMode::raytrace) return;
  if (mode == RenderMode::ssbvb) stats.batch_layers = static_cast<int>(plan.layers.size());
  for (const PlannedLayer& layer : plan.layers) stats.batch_groups += static_cast<int>(layer.groups.size());
}

// What the passes counted on the GPU, after the frame (FrameStats).
void read_counters(const FrameContext& frame) {
  if (!frame.settings.stats) return;
  FrameStats& stats = frame.stats;
  gpu::MarchStats march{};
  std::uint32_t billboards = 0;
  glGetNamedBufferSubData(frame.targets.march_stats, 0, sizeof march, &march);
  glGetNamedBufferSubData(frame.targets.billboard_stats, 0, 4, &billboards);
  stats.slots_filled = march.filled;
  stats.marched_pixels = march.marched;
  const std::uint64_t steps = march.steps_sum_lo | (std::uint64_t(march.steps_sum_hi) << 32);
  stats.mean_steps = march.marched ? double(steps) / march.marched : 0;
  stats.max_steps = march.steps_max;
  stats.billboards = billboards;
  // Billboards drawn by their slots count as the voxels the filter found: one billboard each, as drawn otherwise.
  if (frame.settings.mode == RenderMode::ssbvb && billboards_via(frame) == BillboardsVia::slots) {
    if (frame.settings.draw_filled_slots_only) {
      std::vector<gpu::DrawCommand> commands(filled_draw_commands(frame).size());
      glGetNamedBufferSubData(frame.targets.draws, 0, GLsizeiptr(commands.size() * sizeof(gpu::DrawCommand)),
                              commands.data());
      stats.billboards = 0;
      for (const gpu::DrawCommand& c : commands) stats.billboards += c.vertex_count;
    } else {
      stats.billboards = stats.slots_filled;
    }
  }
  // Instances of which no pre-pass fragment survived the occlusion test.
  if (frame.settings.mode == RenderMode::ssbvb && !frame.plan.instances.empty()) {
    std::vector<std::uint32_t> seen(frame.plan.instances.size());
    glGetNamedBufferSubData(frame.targets.instance_seen, 0, GLsizeiptr(seen.size() * 4), seen.data());
    stats.instances_occluded = static_cast<int>(std::count(seen.begin(), seen.end(), 0u));
  }
  check_gl("frame statistics");
}

// GPU memory by resource: each package once, however many instances share it, and the renderer's targets.
void count_gpu_bytes(const Scene& scene, const FrameTargets& targets, FrameStats& stats) {
  std::vector<const VoxelObject*> objects;
  for (const VoxelInstance& v : scene.voxels)
    if (std::find(objects.begin(), objects.end(), v.object) == objects.end()) objects.push_back(v.object);
  for (const VoxelObject* object : objects)
    for (const auto& [name, bytes] : object->gpu_bytes()) stats.gpu_bytes[name] += bytes;
  for (const MeshObject* mesh : scene.meshes) stats.gpu_bytes["mesh"] += mesh->gpu_bytes();
  stats.gpu_bytes["targets"] = targets.bytes();
}

// The SSBVB passes layer by layer (frame_plan.h): pre-pass, filter, billboards.
void draw_ssbvb(const FrameContext& frame) {
  upload_filter_work(frame);
  for (const PlannedLayer& layer : frame.plan.layers) {
    ++frame.targets.stamp;  // this layer's marks of its tiles (screen_tiles.glsl)
    // The paper's W x H draw reads every slot: the ones outside the layer's rectangle must be empty.
    if (!frame.settings.draw_filled_slots_only) {
      const std::uint32_t empty = EMPTY_POINT;
      glClearNamedBufferData(frame.targets.ssbvb, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &empty);
    }
    draw_proxy_prepass(frame, layer);
    run_ssbvb_filter(frame, layer);
    draw_ssbvb_billboards(frame, layer);
  }
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
}

// The ray tracer an instance at a time: traversal, then the resolve into the G-buffer.
void draw_raytrace(const FrameContext& frame) {
  for (const PlannedLayer& layer : frame.plan.layers) {
    run_svo_raytrace(frame, layer.instances.begin);
    draw_voxel_resolve(frame, layer.instances.begin);
  }
}

}  // namespace

FrameStats Renderer::render(const Scene& scene, const Camera& camera) {
  const auto start = std::chrono::steady_clock::now();
  FrameStats stats;
  LevelStreamer* streamer = begin_streaming();
  const FramePlan plan = plan_frame(scene, camera, settings_, streamer);
  count_plan(plan, settings_.mode, stats);
  const FrameMaterials materials = plan_frame_materials(scene);
  const FrameContext frame{settings_, plan, *targets_, *programs_, *timer_, stats, materials};
  timer_->begin_frame(settings_.stats, settings_.finish_timed_passes);

  clear_counters(frame);
  clear_gbuffer(frame);
  begin_frame_state();
  upload_frame_materials(materials, *targets_);
  draw_meshes(frame, scene, camera);
  if (!plan.instances.empty()) {
    upload_instance_table(plan, *targets_, materials);
    if (settings_.mode == RenderMode::ssbvb) draw_ssbvb(frame);
    if (settings_.mode == RenderMode::points) draw_point_billboards(frame, plan.layers.front());
    if (settings_.mode == RenderMode::raytrace) draw_raytrace(frame);
  }
  // Uploads for the next frames go after this frame's draws (GL keeps what they use alive until they ran).
  if (streamer) {
    streamer->end_frame(stats.stream);
    stats.streaming = true;
  }
  draw_normal_smoothing(frame, camera);
  draw_deferred_shading(frame);
  end_frame_state();
  glFinish();

  if (settings_.stats) timer_->collect(stats);
  read_counters(frame);
  count_gpu_bytes(scene, *targets_, stats);
  stats.cpu_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

LevelStreamer* Renderer::begin_streaming() {
  if (settings_.gpu_budget_bytes == 0 || settings_.mode == RenderMode::mesh) return nullptr;
  if (!streamer_)
    streamer_ = std::make_unique<LevelStreamer>(settings_.gpu_budget_bytes, settings_.upload_bytes_per_frame,
                                                settings_.mode == RenderMode::ssbvb, settings_.lookup,
                                                settings_.wait_for_decodes);
  streamer_->begin_frame();
  return streamer_.get();
}

}  // namespace vxp
