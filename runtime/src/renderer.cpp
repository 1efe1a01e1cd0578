#include "vxp/runtime/renderer.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string>
#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/trigonometric.hpp>
#include <limits>
#include <optional>
#include <tuple>

#include "instance_batches.h"
#include "vxp/formats/codec.h"
#include "vxp/formats/error.h"
#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/gpu_point_cloud.h"
#include "vxp/runtime/gpu_svo.h"
#include "vxp/runtime/mesh_object.h"
#include "vxp/runtime/shader_program.h"
#include "vxp/runtime/voxel_object.h"

namespace vxp {

const char* to_string(RenderMode mode) {
  switch (mode) {
    case RenderMode::ssbvb:
      return "ssbvb";
    case RenderMode::points:
      return "points";
    case RenderMode::raytrace:
      return "raytrace";
    case RenderMode::mesh:
      return "mesh";
  }
  return "?";
}

RenderMode parse_render_mode(const std::string& text) {
  for (RenderMode m : {RenderMode::ssbvb, RenderMode::points, RenderMode::raytrace, RenderMode::mesh})
    if (text == to_string(m)) return m;
  throw Error(ErrorKind::usage, "--mode '" + text + "': expected ssbvb, points, raytrace or mesh");
}

namespace {

constexpr std::uint32_t kStencilTriangle = 1;
constexpr std::uint32_t kStencilVoxel = 2;

GLuint make_texture(GLenum format, int width, int height) {
  GLuint texture = 0;
  glCreateTextures(GL_TEXTURE_2D, 1, &texture);
  glTextureStorage2D(texture, 1, format, width, height);
  glTextureParameteri(texture, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(texture, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTextureParameteri(texture, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(texture, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return texture;
}

GLuint make_framebuffer(std::initializer_list<GLuint> colours, GLuint depth, GLenum depth_attachment) {
  GLuint fbo = 0;
  glCreateFramebuffers(1, &fbo);
  std::vector<GLenum> buffers;
  for (GLuint texture : colours) {
    const GLenum attachment = GL_COLOR_ATTACHMENT0 + static_cast<GLenum>(buffers.size());
    glNamedFramebufferTexture(fbo, attachment, texture, 0);
    buffers.push_back(attachment);
  }
  if (depth) glNamedFramebufferTexture(fbo, depth_attachment, depth, 0);
  glNamedFramebufferDrawBuffers(fbo, static_cast<GLsizei>(buffers.size()), buffers.data());
  if (glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw Error(ErrorKind::environment, "OpenGL: a render target framebuffer is incomplete on this driver");
  return fbo;
}

void set_uniform(const ShaderProgram& p, const char* name, const glm::mat4& m) {
  glUniformMatrix4fv(p.uniform(name), 1, GL_FALSE, glm::value_ptr(m));
}
void set_uniform(const ShaderProgram& p, const char* name, const glm::mat3& m) {
  glUniformMatrix3fv(p.uniform(name), 1, GL_FALSE, glm::value_ptr(m));
}
void set_uniform(const ShaderProgram& p, const char* name, const glm::vec3& v) {
  glUniform3fv(p.uniform(name), 1, glm::value_ptr(v));
}
void set_uniform(const ShaderProgram& p, const char* name, float v) { glUniform1f(p.uniform(name), v); }

// The uniforms of pixel_ray.glsl and of the object's transforms, for any program that uses them.
void set_object_uniforms(const ShaderProgram& p, const ObjectMatrices& m, int width, int height) {
  set_uniform(p, "model_view", m.model_view);
  set_uniform(p, "projection", m.projection);
  set_uniform(p, "normal_to_view", m.normal_to_view);
  set_uniform(p, "view_to_normalized", m.view_to_object);
  glUniform2f(p.uniform("frustum_tan"), m.frustum_tan.x, m.frustum_tan.y);
  set_uniform(p, "far_plane", m.far_plane);
  set_uniform(p, "camera_normalized", m.camera_object);
  set_uniform(p, "ray_t_near", m.ray_t_near);
  glUniform2i(p.uniform("viewport_size"), width, height);
}

// The instance's object id and tint (voxel_surface.glsl, gbuffer_outputs.glsl).
void set_instance_uniforms(const ShaderProgram& p, const VoxelInstance& instance) {
  glUniform1ui(p.uniform("object_id"), instance.id);
  set_uniform(p, "instance_tint", instance.tint);
}

double steady_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

glm::vec3 srgb_to_linear(glm::vec3 c) {
  for (int i = 0; i < 3; ++i) c[i] = c[i] <= 0.04045f ? c[i] / 12.92f : std::pow((c[i] + 0.055f) / 1.055f, 2.4f);
  return c;
}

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

// Dispatches a pixel pass of 8x8 groups over `rect` (see rect_pixel in pixel_ray.glsl).
void dispatch_over(const ShaderProgram& p, const glm::ivec4& rect) {
  glUniform4i(p.uniform("pixel_rect"), rect.x, rect.y, rect.z, rect.w);
  const int w = rect.z - rect.x, h = rect.w - rect.y;
  if (w > 0 && h > 0) glDispatchCompute((w + 7) / 8, (h + 7) / 8, 1);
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

// Each pass's package, ranked by first appearance: batched passes sort by it, and the order must not depend on
// the packages' addresses.
template <typename Pass>
std::vector<std::uint32_t> package_ranks(const std::vector<Pass>& passes) {
  std::vector<const VoxelObject*> objects;
  std::vector<std::uint32_t> rank(passes.size());
  for (std::size_t i = 0; i < passes.size(); ++i) {
    auto it = std::find(objects.begin(), objects.end(), passes[i].instance->object);
    rank[i] = static_cast<std::uint32_t>(it - objects.begin());
    if (it == objects.end()) objects.push_back(passes[i].instance->object);
  }
  return rank;
}

// The passes in ascending order of key(i) (a key that ends with i orders ties as they came).
template <typename Pass, typename Key>
std::vector<const Pass*> sorted_passes(const std::vector<Pass>& passes, Key key) {
  std::vector<std::uint32_t> index(passes.size());
  for (std::size_t i = 0; i < index.size(); ++i) index[i] = static_cast<std::uint32_t>(i);
  std::sort(index.begin(), index.end(), [&](std::uint32_t a, std::uint32_t c) { return key(a) < key(c); });
  std::vector<const Pass*> order(index.size());
  for (std::size_t k = 0; k < index.size(); ++k) order[k] = &passes[index[k]];
  return order;
}

// A bit per point, so that the filter appends a voxel's point once however many pixels find it
// (ssbvb_filter.comp, appended_bits): grown on demand and cleared before each use.
struct AppendedBits {
  GLuint buffer = 0;
  std::uint64_t words = 0;

  AppendedBits() = default;
  AppendedBits(const AppendedBits&) = delete;
  AppendedBits& operator=(const AppendedBits&) = delete;
  ~AppendedBits() { glDeleteBuffers(1, &buffer); }
  // Room for `bits` bits (at least a word), every one cleared.
  void clear(std::uint64_t bits) {
    const std::uint64_t needed = std::max<std::uint64_t>((bits + 31) / 32, 1);
    if (needed > words) {
      glDeleteBuffers(1, &buffer);
      glCreateBuffers(1, &buffer);
      glNamedBufferStorage(buffer, GLsizeiptr(needed * 4), nullptr, GL_DYNAMIC_STORAGE_BIT);
      words = needed;
    }
    const std::uint32_t zero = 0;
    glClearNamedBufferSubData(buffer, GL_R32UI, 0, GLsizeiptr(needed * 4), GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
  }
  std::uint64_t bytes() const { return words * 4; }
};

}  // namespace

namespace {
// VXP_FRAME_HASH_LOG=FILE appends one line per frame read back: the process's command line, the frame's number
// in the process and a checksum of every image. Running the render suites with it before and after a change that
// must not change any frame (a refactor) and comparing the files shows that every frame is bit-identical.
void log_frame_hash(const FrameImages& images) {
  static const char* path = std::getenv("VXP_FRAME_HASH_LOG");
  static int frame = 0;
  if (!path) return;
  auto hash = [](const auto& v) {
    return checksum(std::as_bytes(std::span(v.data(), v.size())));
  };
  std::string command;
  if (FILE* f = std::fopen("/proc/self/cmdline", "rb")) {
    for (int c; (c = std::fgetc(f)) != EOF;) command += c ? char(c) : ' ';
    std::fclose(f);
  }
  if (FILE* log = std::fopen(path, "a")) {
    std::fprintf(log, "%s #%d %dx%d %016llx %016llx %016llx %016llx %016llx %016llx\n", command.c_str(), frame++,
                 images.width, images.height, (unsigned long long)hash(images.colour),
                 (unsigned long long)hash(images.depth), (unsigned long long)hash(images.normal),
                 (unsigned long long)hash(images.albedo), (unsigned long long)hash(images.coverage),
                 (unsigned long long)hash(images.object_id));
    std::fclose(log);
  }
}
}  // namespace

struct Renderer::Targets {
  int width, height;
  GLuint albedo, position, normal, object, smoothed, depth_stencil, colour;
  GLuint entry, world, prepass_depth;
  GLuint gbuffer_fbo, smooth_fbo, shade_fbo, prepass_fbo;
  GLuint ssbvb, march_stats, billboard_stats, filled_ids, filled_draw;
  AppendedBits appended;  // a bit per point of the drawn level
  GLuint empty_vertex_array;

  Targets(int w, int h) : width(w), height(h) {
    albedo = make_texture(GL_RGBA16F, w, h);
    position = make_texture(GL_RGBA32F, w, h);
    normal = make_texture(GL_RGBA16F, w, h);
    object = make_texture(GL_R32UI, w, h);
    smoothed = make_texture(GL_RGBA16F, w, h);
    depth_stencil = make_texture(GL_DEPTH32F_STENCIL8, w, h);
    colour = make_texture(GL_RGBA8, w, h);
    entry = make_texture(GL_RGBA32F, w, h);
    world = make_texture(GL_RGBA32F, w, h);
    prepass_depth = make_texture(GL_DEPTH_COMPONENT32F, w, h);
    gbuffer_fbo = make_framebuffer({albedo, position, normal, object}, depth_stencil, GL_DEPTH_STENCIL_ATTACHMENT);
    smooth_fbo = make_framebuffer({smoothed}, depth_stencil, GL_DEPTH_STENCIL_ATTACHMENT);
    shade_fbo = make_framebuffer({colour}, 0, 0);
    prepass_fbo = make_framebuffer({entry, world}, prepass_depth, GL_DEPTH_ATTACHMENT);
    glCreateBuffers(1, &ssbvb);
    glNamedBufferStorage(ssbvb, GLsizeiptr(w) * h * 4, nullptr, GL_DYNAMIC_STORAGE_BIT);
    glCreateBuffers(1, &filled_ids);
    glNamedBufferStorage(filled_ids, GLsizeiptr(w) * h * 4, nullptr, 0);
    glCreateBuffers(1, &filled_draw);
    glNamedBufferStorage(filled_draw, 16, nullptr, GL_DYNAMIC_STORAGE_BIT);
    glCreateBuffers(1, &march_stats);
    glNamedBufferStorage(march_stats, 16, nullptr, GL_DYNAMIC_STORAGE_BIT);
    glCreateBuffers(1, &billboard_stats);
    glNamedBufferStorage(billboard_stats, 4, nullptr, GL_DYNAMIC_STORAGE_BIT);
    glCreateVertexArrays(1, &empty_vertex_array);
    check_gl("render targets");
  }
  ~Targets() {
    const GLuint textures[] = {albedo,        position, normal, object, smoothed,
                               depth_stencil, colour,   entry,  world,  prepass_depth};
    glDeleteTextures(std::size(textures), textures);
    const GLuint fbos[] = {gbuffer_fbo, smooth_fbo, shade_fbo, prepass_fbo};
    glDeleteFramebuffers(std::size(fbos), fbos);
    const GLuint buffers[] = {ssbvb, march_stats, billboard_stats, filled_ids, filled_draw};
    glDeleteBuffers(std::size(buffers), buffers);
    glDeleteVertexArrays(1, &empty_vertex_array);
  }
  std::uint64_t bytes() const {
    // 8+16+8+4+8+8+4+16+16+4 bytes of targets a pixel, a u32 SSBVB slot and a u32 filled-slot entry.
    return std::uint64_t(width) * height * (8 + 16 + 8 + 4 + 8 + 8 + 4 + 16 + 16 + 4 + 4 + 4) + appended.bytes();
  }
};

struct Renderer::Programs {
  ShaderProgram mesh{{"mesh.vert", "mesh.frag"}};
  ShaderProgram prepass{{"proxy_prepass.vert", "proxy_prepass.frag"}};
  ShaderProgram billboard{{"billboard.vert", "billboard.geom", "billboard.frag"}};
  ShaderProgram resolve{{"fullscreen.vert", "voxel_resolve.frag"}};
  ShaderProgram smooth{{"fullscreen.vert", "smooth_normals.frag"}};
  ShaderProgram shade{{"fullscreen.vert", "deferred_shading.frag"}};
  std::unique_ptr<ShaderProgram> raytrace;                                           // built on first use
  std::map<std::pair<LookupBackend, bool>, std::unique_ptr<ShaderProgram>> filters;  // (back end, batched)
  // The batched passes' variants (INSTANCE_BATCHES), built on first use.
  std::unique_ptr<ShaderProgram> prepass_batched, rect_clear, billboard_batched;
};

// The batched passes' buffers, grown on demand and refilled each frame (glNamedBufferData).
struct Renderer::BatchBuffers {
  GLuint instances = 0;                 // the instance table (instance_table.glsl)
  GLuint instance_seen = 0;             // a word per instance: a pre-pass fragment survived
  GLuint tiles = 0;                     // the filter dispatches' 8x8 tiles
  GLuint draws = 0;                     // an indirect draw command per group
  GLuint filled_pairs = 0;              // (instance, point) per filled slot, each group in its part
  GLuint slot_instances = 0;            // the instance of each SSBVB slot's point
  AppendedBits appended;                // a bit per point of each instance of a layer
  std::vector<std::uint8_t> tile_seen;  // append_rect_tiles's scratch

  BatchBuffers(int width, int height) {
    GLuint* all[] = {&instances, &instance_seen, &tiles, &draws, &filled_pairs, &slot_instances};
    for (GLuint* b : all) glCreateBuffers(1, b);
    glNamedBufferStorage(filled_pairs, GLsizeiptr(width) * height * 8, nullptr, 0);
    glNamedBufferStorage(slot_instances, GLsizeiptr(width) * height * 4, nullptr, 0);
    tile_seen.assign(std::size_t((width + 7) / 8) * ((height + 7) / 8), 0);
  }
  ~BatchBuffers() {
    const GLuint buffers[] = {instances, instance_seen, tiles, draws, filled_pairs, slot_instances};
    glDeleteBuffers(std::size(buffers), buffers);
  }
  static void fill(GLuint buffer, const void* data, std::size_t bytes) {
    glNamedBufferData(buffer, GLsizeiptr(std::max<std::size_t>(bytes, 16)), nullptr, GL_STREAM_DRAW);
    if (bytes) glNamedBufferSubData(buffer, 0, GLsizeiptr(bytes), data);
  }
  std::uint64_t bytes(int width, int height) const { return std::uint64_t(width) * height * 12 + appended.bytes(); }
};

Renderer::Renderer(const RenderSettings& settings) : settings_(settings) {
  if (settings.width < 1 || settings.height < 1 || settings.width > 16384 || settings.height > 16384)
    throw Error(ErrorKind::usage, "--size " + std::to_string(settings.width) + "x" + std::to_string(settings.height) +
                                      ": width and height must be 1..16384");
  if (settings.gpu_budget_bytes > 0 && settings.mode == RenderMode::raytrace)
    throw Error(ErrorKind::usage, "--gpu-budget streams the ssbvb and points modes (raytrace reads the octree)");
  targets_ = std::make_unique<Targets>(settings.width, settings.height);
  programs_ = std::make_unique<Programs>();
}

Renderer::~Renderer() {
  for (const PassTimer& timer : timers_)
    if (timer.start) free_timers_.insert(free_timers_.end(), {timer.start, timer.end});
  if (!free_timers_.empty()) glDeleteQueries(static_cast<GLsizei>(free_timers_.size()), free_timers_.data());
}

// Passes are timed with GL_TIMESTAMP pairs rather than GL_TIME_ELAPSED: llvmpipe answers TIME_ELAPSED
// queries around passes without draws with a raw timestamp.
void Renderer::begin_pass(const char* name) {
  if (!settings_.stats) return;
  if (settings_.finish_timed_passes) {
    glFinish();
    timers_.push_back({name, 0, 0});
    pass_started_ms_ = steady_ms();
    return;
  }
  while (free_timers_.size() < 2) {
    GLuint query = 0;
    glCreateQueries(GL_TIMESTAMP, 1, &query);
    free_timers_.push_back(query);
  }
  const GLuint start = free_timers_.back();
  free_timers_.pop_back();
  const GLuint end = free_timers_.back();
  free_timers_.pop_back();
  timers_.push_back({name, start, end});
  glQueryCounter(start, GL_TIMESTAMP);
}

void Renderer::end_pass() {
  if (!settings_.stats) return;
  if (settings_.finish_timed_passes) {
    glFinish();
    timers_.back().cpu_ms = steady_ms() - pass_started_ms_;
    return;
  }
  glQueryCounter(timers_.back().end, GL_TIMESTAMP);
}

const ShaderProgram& Renderer::filter_program(const GpuLookupTable& table, bool batched) {
  auto& program = programs_->filters[{table.backend(), batched}];
  if (!program) {
    std::vector<std::string> defines = table.shader_defines();
    if (batched) defines.push_back("INSTANCE_BATCHES");
    program = std::make_unique<ShaderProgram>(std::vector<std::string>{"ssbvb_filter.comp"}, defines);
  }
  return *program;
}

std::uint32_t Renderer::choose_level(const VoxelInstance& instance, const Camera& camera) const {
  const VoxelObject& object = *instance.object;
  if (settings_.lod >= 0) return object.stored_level(static_cast<std::uint32_t>(settings_.lod), true);
  const Sphere bounds = instance.source_bounds();
  const double nearest = std::max(glm::length(bounds.centre - camera.eye) - bounds.radius, bounds.radius * 1e-3);
  const double pixel = 2 * nearest * std::tan(glm::radians(camera.fov_y_degrees) / 2) / settings_.height;
  // cell(l) = cell(0) / 2^l <= pixel  <=>  l >= log2(cell(0) / pixel)
  const double wanted = std::ceil(std::log2(instance.cell_size_world(0) / pixel));
  const double finest = object.levels().back();
  return object.stored_level(static_cast<std::uint32_t>(std::clamp(wanted, 0.0, finest)), false);
}

namespace {
double largest_scale(const glm::dmat4& m) {
  return std::max({glm::length(glm::dvec3(m[0])), glm::length(glm::dvec3(m[1])), glm::length(glm::dvec3(m[2]))});
}
Sphere transformed(const glm::dmat4& m, const Sphere& s) {
  return {glm::dvec3(m * glm::dvec4(s.centre, 1)), s.radius * largest_scale(m)};
}
}  // namespace

glm::dmat4 VoxelInstance::model() const { return transform * object->model(); }
Sphere VoxelInstance::source_bounds() const { return transformed(transform, object->source_bounds()); }
Sphere VoxelInstance::grid_bounds() const { return transformed(transform, object->grid_bounds()); }
double VoxelInstance::cell_size_world(std::uint32_t level) const {
  return object->cell_size_world(level) * largest_scale(transform);
}

struct Renderer::InstancePass {
  const VoxelInstance* instance;
  ObjectMatrices m;
  std::uint32_t level;
  glm::ivec4 rect;     // screen_rect
  double distance;     // eye to the instance's grid bounds (0 inside)
  bool back_faces;     // the eye may be inside the proxy or the near plane cut it: draw its back faces
  bool mirrored;       // the model flips handedness: front faces wind clockwise
  bool box_proxy;      // ssbvb: the pre-pass draws the proxy's bounding box (settings.box_proxy_pixels_per_triangle)
  unsigned query = 0;  // occlusion query over the proxy pre-pass (stats only)
};

std::vector<Renderer::InstancePass> Renderer::plan_instances(const Scene& scene, const Camera& camera,
                                                             const DepthRange& depth, FrameStats& stats) {
  const Targets& t = *targets_;
  const double aspect = double(t.width) / t.height;
  const double pixels_per_tan = t.height / (2 * std::tan(glm::radians(camera.fov_y_degrees) / 2));
  std::vector<InstancePass> passes;
  for (const VoxelInstance& instance : scene.voxels) {
    InstancePass pass{};
    pass.instance = &instance;
    pass.m = object_matrices(camera, depth, aspect, instance.model());
    if (outside_frustum(pass.m)) {
      ++stats.objects_culled;
      continue;
    }
    const Sphere source = instance.source_bounds(), grid = instance.grid_bounds();
    const double to_source = glm::length(source.centre - camera.eye);
    if (settings_.skip_below_pixels > 0 && to_source > source.radius &&
        2 * source.radius / to_source * pixels_per_tan < settings_.skip_below_pixels) {
      ++stats.objects_skipped;
      continue;
    }
    const double to_grid = glm::length(grid.centre - camera.eye);
    pass.distance = std::max(to_grid - grid.radius, 0.0);
    // The proxy may reach a little outside the grid box (it encloses voxels with a margin): a quarter radius.
    pass.back_faces = to_grid - 1.25 * grid.radius <= depth.near_plane;
    pass.mirrored = glm::determinant(glm::dmat3(instance.model())) < 0;
    pass.level = choose_level(instance, camera);
    if (streamer_ && settings_.gpu_budget_bytes > 0) {
      const glm::dmat4 mvp = glm::dmat4(pass.m.projection) * glm::dmat4(pass.m.model_view);
      pass.level =
          streamer_->level_for(*instance.object, pass.level, pass.distance,
                               [&](const glm::dvec3& lo, const glm::dvec3& hi) { return box_view(mvp, lo, hi); });
    }
    pass.rect = screen_rect(pass.m, t.width, t.height);
    if (settings_.mode == RenderMode::ssbvb && settings_.box_proxy_pixels_per_triangle > 0) {
      const double pixels = double(pass.rect.z - pass.rect.x) * (pass.rect.w - pass.rect.y);
      pass.box_proxy = pixels < settings_.box_proxy_pixels_per_triangle * instance.object->proxy().triangle_count();
      stats.objects_box_proxy += pass.box_proxy;
    }
    passes.push_back(pass);
  }
  std::stable_sort(passes.begin(), passes.end(),
                   [](const InstancePass& a, const InstancePass& b) { return a.distance < b.distance; });
  stats.objects_drawn = static_cast<int>(passes.size());
  for (const InstancePass& pass : passes) ++stats.objects_per_level[pass.level];
  if (!passes.empty()) stats.level = static_cast<int>(passes.front().level);
  return passes;
}

FrameStats Renderer::render(const Scene& scene, const Camera& camera) {
  const auto start = std::chrono::steady_clock::now();
  FrameStats stats;
  Targets& t = *targets_;
  const double aspect = double(t.width) / t.height;

  // One depth range for the whole scene, so voxels and triangles share one depth buffer.
  std::optional<Sphere> bounds;
  auto include = [&](const Sphere& s) { bounds = bounds ? enclose(*bounds, s) : s; };
  for (const VoxelInstance& v : scene.voxels) include(v.grid_bounds());
  for (const MeshObject* m : scene.meshes) include(m->bounds());
  const DepthRange depth = depth_range_for(camera, bounds.value_or(Sphere{}));

  if (settings_.stats) {
    const std::uint32_t zero = 0;
    glClearNamedBufferData(t.march_stats, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    glClearNamedBufferData(t.billboard_stats, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
  }

  glViewport(0, 0, t.width, t.height);
  begin_pass("clear");
  const float zero4[4] = {0, 0, 0, 0};
  for (int i = 0; i < 3; ++i) glClearNamedFramebufferfv(t.gbuffer_fbo, GL_COLOR, i, zero4);
  const GLuint no_object[4] = {kNoObject, 0, 0, 0};
  glClearNamedFramebufferuiv(t.gbuffer_fbo, GL_COLOR, 3, no_object);
  glClearNamedFramebufferfi(t.gbuffer_fbo, GL_DEPTH_STENCIL, 0, 0.0f, 0);  // reversed Z: 0 is infinitely far
  end_pass();

  // Reversed-Z depth (camera.h projection_matrix): NDC z in [0, 1], nearer is greater.
  glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_GREATER);
  glDepthMask(GL_TRUE);
  glDisable(GL_CULL_FACE);
  glEnable(GL_STENCIL_TEST);
  glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
  glStencilMask(0xFF);

  if (!scene.meshes.empty()) {
    begin_pass("mesh");
    glBindFramebuffer(GL_FRAMEBUFFER, t.gbuffer_fbo);
    glStencilFunc(GL_ALWAYS, kStencilTriangle, 0xFF);
    const ShaderProgram& p = programs_->mesh;
    p.use();
    for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
      const ObjectMatrices m = object_matrices(camera, depth, aspect, scene.meshes[i]->model());
      set_object_uniforms(p, m, t.width, t.height);
      glUniform1ui(p.uniform("object_id"), scene.mesh_id_base + static_cast<std::uint32_t>(i));
      scene.meshes[i]->draw();
    }
    end_pass();
    check_gl("mesh pass");
  }

  // Voxel instances nearest first, so that each one's proxy pre-pass is tested against what lies in front.
  counted_lookups_.clear();
  const bool streaming = settings_.gpu_budget_bytes > 0 && settings_.mode != RenderMode::mesh;
  if (streaming && !streamer_)
    streamer_ = std::make_unique<LevelStreamer>(settings_.gpu_budget_bytes, settings_.upload_bytes_per_frame,
                                                settings_.mode == RenderMode::ssbvb, settings_.lookup,
                                                settings_.wait_for_decodes);
  if (streaming) streamer_->begin_frame();
  std::vector<InstancePass> passes;
  if (settings_.mode != RenderMode::mesh) passes = plan_instances(scene, camera, depth, stats);
  const bool batched =
      settings_.batch_instances && ((settings_.mode == RenderMode::ssbvb && settings_.draw_filled_slots_only) ||
                                    settings_.mode == RenderMode::points);
  if (batched && settings_.mode == RenderMode::ssbvb)
    draw_batched_ssbvb(passes, stats);
  else if (batched)
    draw_batched_points(passes, stats);
  else
    for (InstancePass& pass : passes) draw_voxel_instance(pass, stats);
  // Uploads for the next frames go after this frame's draws (GL keeps what they use alive until they ran).
  if (streaming) {
    streamer_->end_frame(stats.stream);
    stats.streaming = true;
  }

  // Smoothing: the smoothed target starts as a copy of the normals, then the stencil limits the Gaussian
  // to voxel pixels, so triangle pixels keep their normals bit for bit (paper 5.3).
  begin_pass("smooth");
  glCopyImageSubData(t.normal, GL_TEXTURE_2D, 0, 0, 0, 0, t.smoothed, GL_TEXTURE_2D, 0, 0, 0, 0, t.width, t.height, 1);
  if (settings_.smoothing && settings_.smooth_max > 0 && !passes.empty()) {
    glBindFramebuffer(GL_FRAMEBUFFER, t.smooth_fbo);
    glDisable(GL_DEPTH_TEST);
    glStencilFunc(GL_EQUAL, kStencilVoxel, 0xFF);
    glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    const ShaderProgram& p = programs_->smooth;
    p.use();
    // Eq. 1's distance unit and the depth tolerance of the nearest instance: the one that fills the most pixels.
    const VoxelInstance& nearest = *passes.front().instance;
    const glm::dmat4 projection = projection_matrix(camera, depth, aspect);
    set_uniform(p, "inverse_projection", glm::mat4(glm::inverse(projection)));
    glUniform2i(p.uniform("viewport_size"), t.width, t.height);
    set_uniform(p, "max_intensity", settings_.smooth_max);
    set_uniform(p, "min_distance", settings_.smooth_min_distance);
    set_uniform(p, "distance_unit", static_cast<float>(nearest.source_bounds().radius));
    set_uniform(p, "depth_tolerance", static_cast<float>(2 * nearest.cell_size_world(passes.front().level)));
    glBindTextureUnit(0, t.normal);
    glBindTextureUnit(1, t.position);
    glBindVertexArray(t.empty_vertex_array);
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
  end_pass();
  check_gl("smoothing pass");

  begin_pass("shade");
  glDisable(GL_STENCIL_TEST);
  glDisable(GL_DEPTH_TEST);
  glBindFramebuffer(GL_FRAMEBUFFER, t.shade_fbo);
  {
    const ShaderProgram& p = programs_->shade;
    p.use();
    const int lights = static_cast<int>(std::min<std::size_t>(settings_.lights.size(), kMaxLights));
    glUniform1i(p.uniform("light_count"), lights);
    for (int i = 0; i < lights; ++i) {
      char direction[32], colour[32];
      std::snprintf(direction, sizeof direction, "light_direction[%d]", i);
      std::snprintf(colour, sizeof colour, "light_colour[%d]", i);
      set_uniform(p, direction, glm::normalize(settings_.lights[i].direction));
      set_uniform(p, colour, settings_.lights[i].colour);
    }
    set_uniform(p, "ambient", settings_.ambient);
    glUniform1i(p.uniform("blinn_phong"), settings_.blinn_phong);
    set_uniform(p, "specular", 0.25f);
    set_uniform(p, "shininess", 40.0f);
    set_uniform(p, "background", srgb_to_linear(settings_.background));
    glBindTextureUnit(0, t.albedo);
    glBindTextureUnit(1, t.position);
    glBindTextureUnit(2, t.smoothed);
    glBindVertexArray(t.empty_vertex_array);
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
  end_pass();
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  // GL's default depth convention back for whatever else draws in this context (an engine embedding us).
  glClipControl(GL_LOWER_LEFT, GL_NEGATIVE_ONE_TO_ONE);
  check_gl("shading pass");
  glFinish();

  if (settings_.stats) {
    for (const PassTimer& timer : timers_) {
      double ms = timer.cpu_ms;
      if (timer.start) {
        GLuint64 start = 0, end = 0;
        glGetQueryObjectui64v(timer.start, GL_QUERY_RESULT, &start);
        glGetQueryObjectui64v(timer.end, GL_QUERY_RESULT, &end);
        ms = end > start ? (end - start) / 1e6 : 0.0;
        free_timers_.push_back(timer.start);
        free_timers_.push_back(timer.end);
      }
      // Passes of the same name (one per instance) are summed, in the order they first ran.
      auto same = std::find_if(stats.gpu_ms.begin(), stats.gpu_ms.end(),
                               [&](const auto& pass) { return pass.first == timer.name; });
      if (same == stats.gpu_ms.end())
        stats.gpu_ms.emplace_back(timer.name, ms);
      else
        same->second += ms;
      stats.gpu_total_ms += ms;
    }
    timers_.clear();
    std::uint32_t march[4] = {}, billboards = 0;
    glGetNamedBufferSubData(t.march_stats, 0, sizeof march, march);
    glGetNamedBufferSubData(t.billboard_stats, 0, 4, &billboards);
    stats.slots_filled = march[0];
    const std::uint64_t steps = march[1] | (std::uint64_t(march[2]) << 32);
    stats.mean_steps = march[0] ? double(steps) / march[0] : 0;
    stats.max_steps = march[3];
    stats.billboards = billboards;
    check_gl("frame statistics");
  }
  if (settings_.stats && batched && settings_.mode == RenderMode::ssbvb && !passes.empty()) {
    std::vector<std::uint32_t> seen(passes.size());
    glGetNamedBufferSubData(batch_->instance_seen, 0, GLsizeiptr(seen.size() * 4), seen.data());
    stats.objects_occluded += static_cast<int>(std::count(seen.begin(), seen.end(), 0u));
  }
  if (settings_.stats) {
    for (const InstancePass& pass : passes) {
      if (!pass.query) continue;
      GLuint passed = 1;
      glGetQueryObjectuiv(pass.query, GL_QUERY_RESULT, &passed);
      stats.objects_occluded += passed == 0;
      free_queries_.push_back(pass.query);
    }
  }
  std::vector<const VoxelObject*> objects;  // each once, however many instances share it
  for (const VoxelInstance& v : scene.voxels)
    if (std::find(objects.begin(), objects.end(), v.object) == objects.end()) objects.push_back(v.object);
  for (const VoxelObject* object : objects)
    for (const auto& [name, bytes] : object->gpu_bytes()) stats.gpu_bytes[name] += bytes;
  for (const MeshObject* mesh : scene.meshes) stats.gpu_bytes["mesh"] += mesh->gpu_bytes();
  stats.gpu_bytes["targets"] = t.bytes() + (batch_ ? batch_->bytes(t.width, t.height) : 0);
  stats.cpu_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

void Renderer::draw_voxel_instance(InstancePass& pass, FrameStats& stats) {
  Targets& t = *targets_;
  VoxelObject& object = *pass.instance->object;
  const ObjectMatrices& m = pass.m;
  const std::uint32_t level = pass.level;
  const glm::ivec4 rect = pass.rect;
  const int rect_width = rect.z - rect.x, rect_height = rect.w - rect.y;
  // The filter and the ray tracer write every slot of the instance's rectangle and the billboards stay
  // inside it, so other slots may keep an earlier instance's ids; only the paper's W x H draw reads them all.
  if (settings_.mode == RenderMode::ssbvb && !settings_.draw_filled_slots_only) {
    const std::uint32_t empty = 0xFFFFFFFFu;  // the empty slot (lookup.glsl LOOKUP_EMPTY)
    glClearNamedBufferData(t.ssbvb, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &empty);
  }
  if (settings_.mode != RenderMode::points) stats.filter_pixels += std::uint64_t(rect_width) * rect_height;
  const GpuPointCloud& points = object.points(level);
  const float cell_size = static_cast<float>(2.0 / std::ldexp(1.0, static_cast<int>(level)));

  if (settings_.mode == RenderMode::ssbvb) {
    const GpuLookupTable& lookup = object.lookup(level, settings_.lookup);
    const GpuProxy& proxy = object.proxy();
    // Each lookup table once, however many instances draw it.
    if (std::find(counted_lookups_.begin(), counted_lookups_.end(), &lookup) == counted_lookups_.end()) {
      counted_lookups_.push_back(&lookup);
      stats.pages_resident += lookup.pages_resident();
    }

    begin_pass("proxy");
    glBindFramebuffer(GL_FRAMEBUFFER, t.prepass_fbo);
    // Clears and the draw stay inside the instance's rectangle: the filter reads nothing outside it.
    glEnable(GL_SCISSOR_TEST);
    glScissor(rect.x, rect.y, rect_width, rect_height);
    const float zero4[4] = {0, 0, 0, 0};
    glClearNamedFramebufferfv(t.prepass_fbo, GL_COLOR, 0, zero4);
    glClearNamedFramebufferfv(t.prepass_fbo, GL_COLOR, 1, zero4);
    glClearNamedFramebufferfi(t.prepass_fbo, GL_DEPTH_STENCIL, 0, 0.0f, 0);  // reversed Z
    glDisable(GL_STENCIL_TEST);
    const ShaderProgram& pre = programs_->prepass;
    pre.use();
    set_object_uniforms(pre, m, t.width, t.height);
    set_uniform(pre, "object_id", static_cast<float>(pass.instance->id));
    glUniform1i(pre.uniform("occlusion_test"), settings_.occlusion_culling);
    set_uniform(pre, "occlusion_margin", static_cast<float>(2 * pass.instance->cell_size_world(level)));
    glBindTextureUnit(1, t.position);
    glFrontFace(pass.mirrored ? GL_CW : GL_CCW);
    if (!pass.back_faces) {
      glEnable(GL_CULL_FACE);
      glCullFace(GL_BACK);
    }
    if (settings_.stats) {
      if (free_queries_.empty()) {
        GLuint query = 0;
        glCreateQueries(GL_ANY_SAMPLES_PASSED, 1, &query);
        free_queries_.push_back(query);
      }
      pass.query = free_queries_.back();
      free_queries_.pop_back();
      glBeginQuery(GL_ANY_SAMPLES_PASSED, pass.query);
    }
    proxy.draw(pass.box_proxy);
    if (settings_.stats) glEndQuery(GL_ANY_SAMPLES_PASSED);
    glDisable(GL_CULL_FACE);
    glFrontFace(GL_CCW);
    glDisable(GL_SCISSOR_TEST);
    glEnable(GL_STENCIL_TEST);
    end_pass();
    check_gl("proxy pre-pass");

    begin_pass("filter");
    const ShaderProgram& filter = filter_program(lookup);
    filter.use();
    set_object_uniforms(filter, m, t.width, t.height);
    lookup.bind(filter);
    glUniform1i(filter.uniform("count_steps"), settings_.stats);
    glUniform1i(filter.uniform("append_filled"), settings_.draw_filled_slots_only);
    glUniform1i(filter.uniform("trust_front_faces"), !pass.back_faces);
    const GLuint draw_command[4] = {0, 1, 0, 0};  // vertex count, instances, first vertex, base instance
    glNamedBufferSubData(t.filled_draw, 0, sizeof draw_command, draw_command);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, t.filled_ids);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 8, t.filled_draw);
    if (settings_.draw_filled_slots_only) {
      t.appended.clear(points.size());
      glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 9, t.appended.buffer);
    }
    glBindImageTexture(0, t.entry, 0, GL_FALSE, 0, GL_READ_ONLY, GL_RGBA32F);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, t.ssbvb);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, t.march_stats);
    dispatch_over(filter, rect);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_COMMAND_BARRIER_BIT);
    end_pass();
    check_gl("SSBVB filter");
  } else if (settings_.mode == RenderMode::raytrace) {
    const GpuSvo& svo = object.svo(level);
    if (!programs_->raytrace)
      programs_->raytrace = std::make_unique<ShaderProgram>(std::vector<std::string>{"raytrace.comp"});
    begin_pass("raytrace");
    const ShaderProgram& p = *programs_->raytrace;
    p.use();
    set_object_uniforms(p, m, t.width, t.height);
    glUniform1i(p.uniform("count_steps"), settings_.stats);
    svo.bind(p);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, t.ssbvb);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, t.march_stats);
    dispatch_over(p, rect);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    end_pass();
    check_gl("SVO ray tracer");
  }

  glBindFramebuffer(GL_FRAMEBUFFER, t.gbuffer_fbo);
  glEnable(GL_DEPTH_TEST);
  glStencilFunc(GL_ALWAYS, kStencilVoxel, 0xFF);
  glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
  glBindTextureUnit(3, points.records_texture());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, t.ssbvb);
  glBindVertexArray(t.empty_vertex_array);
  if (settings_.mode == RenderMode::raytrace) {
    begin_pass("resolve");
    const ShaderProgram& p = programs_->resolve;
    p.use();
    set_object_uniforms(p, m, t.width, t.height);
    set_instance_uniforms(p, *pass.instance);
    set_uniform(p, "cell_size", cell_size);
    // Only the rectangle: the slots outside it may hold an earlier instance's ids.
    glEnable(GL_SCISSOR_TEST);
    glScissor(rect.x, rect.y, rect_width, rect_height);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glDisable(GL_SCISSOR_TEST);
    end_pass();
    check_gl("resolve pass");
    return;
  }
  begin_pass("billboards");
  const ShaderProgram& p = programs_->billboard;
  p.use();
  set_object_uniforms(p, m, t.width, t.height);
  set_instance_uniforms(p, *pass.instance);
  set_uniform(p, "cell_size", cell_size);
  const bool from_ssbvb = settings_.mode == RenderMode::ssbvb;
  // A slot holds the first voxel its pixel's ray meets, visible by construction: dropping it as back-facing
  // would open a hole (an eye inside an object sees nothing but back faces). Among all points, most
  // back-facing ones are hidden, and dropping them saves fragment work.
  set_uniform(p, "backface_cos", from_ssbvb ? -2.0f : settings_.backface_cos);
  glUniform1i(p.uniform("count_billboards"), settings_.stats);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, t.billboard_stats);
  if (from_ssbvb && settings_.draw_filled_slots_only) {
    glUniform1i(p.uniform("id_source"), 2);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, t.filled_ids);
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, t.filled_draw);
    glDrawArraysIndirect(GL_POINTS, nullptr);
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
  } else {
    glUniform1i(p.uniform("id_source"), from_ssbvb ? 1 : 0);
    const std::uint64_t count = from_ssbvb ? std::uint64_t(t.width) * t.height : points.size();
    if (count > 0) glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(count));
  }
  end_pass();
  check_gl("billboard pass");
}

// ---- Batched passes (issue 7; runtime/src/instance_batches.h) ----

namespace {

// One entry of the frame's instance table, laid out as shaders/instance_table.glsl's FrameInstance (std430).
struct GpuFrameInstance {
  glm::mat4 model_view;
  glm::vec4 normal_to_view[3];  // mat3 columns, each padded to a vec4
  glm::vec4 view_to_object[3];
  glm::vec4 camera_object;  // w: occlusion margin
  glm::vec4 tint;
  glm::ivec4 rect;
  glm::uvec4 ids;  // x: object id, y: first appended-point bit (~0: none), z: trust front faces
};
static_assert(sizeof(GpuFrameInstance) == 224, "instance_table.glsl's FrameInstance is 224 bytes");

constexpr std::uint32_t kNoBits = 0xFFFFFFFFu;
// Appended-point bits of one layer at most (32 MiB); instances beyond append every filled slot (the same frame,
// more billboards).
constexpr std::uint64_t kMaxAppendedBits = std::uint64_t(1) << 28;
// The prepass depth target's clear value, for the batched passes' rectangle clears (rect_clear.frag): what the
// per-instance pre-pass clears it to (reversed Z: 0 is infinitely far).
constexpr float kPrepassClearDepth = 0.0f;

// The uniforms of pixel_ray.glsl for a batched program: the frame's view with the identity object (rotation
// identity, eye at the origin), so pixel_ray() gives view-space rays that instance_pixel_ray maps per instance.
void set_view_uniforms(const ShaderProgram& p, const ObjectMatrices& any_instance, int width, int height) {
  ObjectMatrices view = any_instance;
  view.view_to_object = glm::mat3(1.0f);
  view.camera_object = glm::vec3(0.0f);
  set_object_uniforms(p, view, width, height);
}

}  // namespace

void Renderer::upload_instance_table(const std::vector<const InstancePass*>& order,
                                     const std::vector<std::uint32_t>& bit_bases) {
  std::vector<GpuFrameInstance> table(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    const InstancePass& pass = *order[i];
    GpuFrameInstance& e = table[i];
    e.model_view = pass.m.model_view;
    for (int c = 0; c < 3; ++c) {
      e.normal_to_view[c] = glm::vec4(pass.m.normal_to_view[c], 0.0f);
      e.view_to_object[c] = glm::vec4(pass.m.view_to_object[c], 0.0f);
    }
    e.camera_object =
        glm::vec4(pass.m.camera_object, static_cast<float>(2 * pass.instance->cell_size_world(pass.level)));
    e.tint = glm::vec4(pass.instance->tint, 1.0f);
    e.rect = pass.rect;
    // z: whether the filter may start at the proxy's front face (the per-instance filter's trust_front_faces).
    e.ids = glm::uvec4(pass.instance->id, bit_bases.empty() ? kNoBits : bit_bases[i], pass.back_faces ? 0u : 1u, 0);
  }
  BatchBuffers::fill(batch_->instances, table.data(), table.size() * sizeof(GpuFrameInstance));
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 10, batch_->instances);
}

// The SSBVB passes per layer of instances whose screen rectangles do not overlap (instance_batches.h), and
// inside a layer per package and level: a rectangle clear and a proxy pre-pass per layer (a draw per package,
// level and face setting), then per package and level one filter dispatch over the tiles of its rectangles and
// one indirect billboard draw of its filled slots. Two synchronisations a layer instead of per instance.
void Renderer::draw_batched_ssbvb(const std::vector<InstancePass>& passes, FrameStats& stats) {
  if (passes.empty()) return;
  Targets& t = *targets_;
  if (!batch_) batch_ = std::make_unique<BatchBuffers>(t.width, t.height);
  BatchBuffers& b = *batch_;

  // The table order: by layer, then package, level and face setting, nearest first inside those.
  std::vector<glm::ivec4> rects(passes.size());
  for (std::size_t i = 0; i < passes.size(); ++i) rects[i] = passes[i].rect;
  const std::vector<std::uint32_t> layers = overlap_layers(rects, t.width, t.height);
  const std::vector<std::uint32_t> object_rank = package_ranks(passes);
  const std::vector<const InstancePass*> order = sorted_passes(passes, [&](std::uint32_t i) {
    return std::make_tuple(layers[i], object_rank[i], passes[i].level, passes[i].mirrored, passes[i].back_faces,
                           passes[i].box_proxy, i);
  });
  auto layer_of = [&](std::uint32_t k) { return layers[order[k] - passes.data()]; };  // of table entry k

  // Layers, and groups (package, level) inside them: ranges of the table.
  struct Group {
    std::uint32_t begin, end;
    std::uint32_t tile_base, tile_count;
    std::uint32_t draw;  // its indirect command
  };
  struct Layer {
    std::uint32_t begin, end;
    std::uint64_t bits;
    std::vector<Group> groups;
  };
  std::vector<Layer> plan;
  std::vector<std::uint32_t> bit_bases(order.size());
  std::vector<glm::uvec2> tiles;
  std::vector<std::array<std::uint32_t, 4>> commands;  // vertex count, instances, first vertex, base instance
  std::vector<glm::ivec4> group_rects;
  for (std::uint32_t k = 0; k < order.size();) {
    Layer layer{k, k, 0, {}};
    std::uint64_t filled_base = 0;
    while (k < order.size() && layer_of(k) == layer_of(layer.begin)) {
      Group g{k, k, static_cast<std::uint32_t>(tiles.size()), 0, static_cast<std::uint32_t>(commands.size())};
      const InstancePass& first = *order[k];
      group_rects.clear();
      std::uint64_t area = 0;
      const std::uint64_t points = first.instance->object->points(first.level).size();
      for (; k < order.size() && layer_of(k) == layer_of(layer.begin) &&
             order[k]->instance->object == first.instance->object && order[k]->level == first.level;
           ++k) {
        const glm::ivec4& r = order[k]->rect;
        group_rects.push_back(r);
        area += std::uint64_t(r.z - r.x) * (r.w - r.y);
        if (layer.bits + points <= kMaxAppendedBits) {
          bit_bases[k] = static_cast<std::uint32_t>(layer.bits);
          layer.bits += points;
        } else {
          bit_bases[k] = kNoBits;
        }
      }
      g.end = k;
      append_rect_tiles(group_rects.data(), group_rects.size(), t.width, t.height, 8, b.tile_seen, tiles);
      g.tile_count = static_cast<std::uint32_t>(tiles.size()) - g.tile_base;
      // The group's filled entries are at most its rectangles' pixels, and the rectangles of a layer are
      // disjoint: the parts fit the W x H list one after the other.
      commands.push_back({0, 1, static_cast<std::uint32_t>(filled_base), 0});
      filled_base += area;
      layer.groups.push_back(g);
    }
    layer.end = k;
    plan.push_back(std::move(layer));
  }
  stats.batch_layers += static_cast<int>(plan.size());
  stats.batch_groups += static_cast<int>(commands.size());

  upload_instance_table(order, bit_bases);
  BatchBuffers::fill(b.tiles, tiles.data(), tiles.size() * sizeof(glm::uvec2));
  BatchBuffers::fill(b.draws, commands.data(), commands.size() * 16);
  {
    const std::vector<std::uint32_t> unseen(order.size(), 0);
    BatchBuffers::fill(b.instance_seen, unseen.data(), unseen.size() * 4);
  }
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, t.ssbvb);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, t.march_stats);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, t.billboard_stats);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, b.tiles);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 8, b.draws);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 11, b.slot_instances);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 12, b.filled_pairs);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 13, b.instance_seen);

  Programs& programs = *programs_;
  if (!programs.prepass_batched) {
    programs.prepass_batched =
        std::make_unique<ShaderProgram>(std::vector<std::string>{"proxy_prepass.vert", "proxy_prepass.frag"},
                                        std::vector<std::string>{"INSTANCE_BATCHES"});
    programs.rect_clear =
        std::make_unique<ShaderProgram>(std::vector<std::string>{"rect_clear.vert", "rect_clear.frag"});
  }
  const ObjectMatrices& view = passes.front().m;
  GLint depth_func = GL_LESS;
  glGetIntegerv(GL_DEPTH_FUNC, &depth_func);

  for (const Layer& layer : plan) {
    if (layer.bits > 0) b.appended.clear(layer.bits);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 9, b.appended.buffer);

    begin_pass("proxy");
    glBindFramebuffer(GL_FRAMEBUFFER, t.prepass_fbo);
    glDisable(GL_STENCIL_TEST);
    {
      const ShaderProgram& p = *programs.rect_clear;
      p.use();
      set_view_uniforms(p, view, t.width, t.height);
      glUniform1i(p.uniform("instance_base"), static_cast<GLint>(layer.begin));
      set_uniform(p, "clear_depth", kPrepassClearDepth);
      glDepthFunc(GL_ALWAYS);
      glBindVertexArray(t.empty_vertex_array);
      glDrawArraysInstanced(GL_TRIANGLES, 0, 6, static_cast<GLsizei>(layer.end - layer.begin));
      glDepthFunc(static_cast<GLenum>(depth_func));
    }
    const ShaderProgram& pre = *programs.prepass_batched;
    pre.use();
    set_view_uniforms(pre, view, t.width, t.height);
    glUniform1i(pre.uniform("occlusion_test"), settings_.occlusion_culling);
    glBindTextureUnit(1, t.position);
    for (std::uint32_t k = layer.begin; k < layer.end;) {
      // A draw per run of one package, face setting and proxy (the levels of one package share its proxy).
      const InstancePass& first = *order[k];
      std::uint32_t end = k;
      while (end < layer.end && order[end]->instance->object == first.instance->object &&
             order[end]->mirrored == first.mirrored && order[end]->back_faces == first.back_faces &&
             order[end]->box_proxy == first.box_proxy)
        ++end;
      glUniform1i(pre.uniform("instance_base"), static_cast<GLint>(k));
      glFrontFace(first.mirrored ? GL_CW : GL_CCW);
      if (!first.back_faces) {
        glEnable(GL_CULL_FACE);
        glCullFace(GL_BACK);
      }
      first.instance->object->proxy().draw_instances(static_cast<int>(end - k), first.box_proxy);
      glDisable(GL_CULL_FACE);
      glFrontFace(GL_CCW);
      k = end;
    }
    glEnable(GL_STENCIL_TEST);
    end_pass();
    check_gl("batched proxy pre-pass");

    begin_pass("filter");
    for (const Group& g : layer.groups) {
      const InstancePass& first = *order[g.begin];
      VoxelObject& object = *first.instance->object;
      const GpuLookupTable& lookup = object.lookup(first.level, settings_.lookup);
      if (std::find(counted_lookups_.begin(), counted_lookups_.end(), &lookup) == counted_lookups_.end()) {
        counted_lookups_.push_back(&lookup);
        stats.pages_resident += lookup.pages_resident();
      }
      stats.filter_pixels += std::uint64_t(g.tile_count) * 64;
      const ShaderProgram& filter = filter_program(lookup, true);
      filter.use();
      set_view_uniforms(filter, view, t.width, t.height);
      lookup.bind(filter);
      glUniform1i(filter.uniform("count_steps"), settings_.stats);
      glUniform1i(filter.uniform("tile_base"), static_cast<GLint>(g.tile_base));
      glUniform1i(filter.uniform("tile_count"), static_cast<GLint>(g.tile_count));
      glUniform1i(filter.uniform("group_begin"), static_cast<GLint>(g.begin));
      glUniform1i(filter.uniform("group_end"), static_cast<GLint>(g.end));
      glUniform1i(filter.uniform("group_draw"), static_cast<GLint>(g.draw));
      glBindImageTexture(0, t.entry, 0, GL_FALSE, 0, GL_READ_ONLY, GL_RGBA32F);
      constexpr std::uint32_t kTilesPerRow = 32768;  // ssbvb_filter.comp
      if (g.tile_count > 0)
        glDispatchCompute(std::min(g.tile_count, kTilesPerRow), (g.tile_count + kTilesPerRow - 1) / kTilesPerRow, 1);
    }
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_COMMAND_BARRIER_BIT);
    end_pass();
    check_gl("batched SSBVB filter");

    // As per instance: a slot's voxel is visible by construction, never dropped as back-facing.
    const ShaderProgram& p = use_batched_billboards(view, -2.0f, 2);
    begin_pass("billboards");
    glBindVertexArray(t.empty_vertex_array);
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, b.draws);
    for (const Group& g : layer.groups) {
      const InstancePass& first = *order[g.begin];
      const GpuPointCloud& points = first.instance->object->points(first.level);
      glBindTextureUnit(3, points.records_texture());
      set_uniform(p, "cell_size", static_cast<float>(2.0 / std::ldexp(1.0, static_cast<int>(first.level))));
      glDrawArraysIndirect(GL_POINTS, reinterpret_cast<const void*>(std::uintptr_t(g.draw) * 16));
    }
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
    end_pass();
    check_gl("batched billboard pass");
  }
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
}

// The batched billboard program (built on first use, so before the pass's timer starts), bound with the G-buffer
// and the voxel stencil, for the frame's `view`, dropping voxels facing away beyond `backface_cos`, its ids from
// `id_source` (billboard.vert).
const ShaderProgram& Renderer::use_batched_billboards(const ObjectMatrices& view, float backface_cos, int id_source) {
  Programs& programs = *programs_;
  if (!programs.billboard_batched)
    programs.billboard_batched =
        std::make_unique<ShaderProgram>(std::vector<std::string>{"billboard.vert", "billboard.geom", "billboard.frag"},
                                        std::vector<std::string>{"INSTANCE_BATCHES"});
  const Targets& t = *targets_;
  glBindFramebuffer(GL_FRAMEBUFFER, t.gbuffer_fbo);
  glEnable(GL_DEPTH_TEST);
  glStencilFunc(GL_ALWAYS, kStencilVoxel, 0xFF);
  glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
  const ShaderProgram& p = *programs.billboard_batched;
  p.use();
  set_view_uniforms(p, view, t.width, t.height);
  set_uniform(p, "backface_cos", backface_cos);
  glUniform1i(p.uniform("count_billboards"), settings_.stats);
  glUniform1i(p.uniform("id_source"), id_source);
  return p;
}

// The points mode per package and level: one instanced draw of the level's points for all its instances.
void Renderer::draw_batched_points(const std::vector<InstancePass>& passes, FrameStats& stats) {
  if (passes.empty()) return;
  Targets& t = *targets_;
  if (!batch_) batch_ = std::make_unique<BatchBuffers>(t.width, t.height);
  const std::vector<std::uint32_t> object_rank = package_ranks(passes);
  const std::vector<const InstancePass*> order =
      sorted_passes(passes, [&](std::uint32_t i) { return std::make_tuple(object_rank[i], passes[i].level, i); });
  upload_instance_table(order, {});

  const ShaderProgram& p = use_batched_billboards(passes.front().m, settings_.backface_cos, 0);
  begin_pass("billboards");
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, t.billboard_stats);
  glBindVertexArray(t.empty_vertex_array);
  for (std::uint32_t k = 0; k < order.size();) {
    const InstancePass& first = *order[k];
    std::uint32_t end = k;
    while (end < order.size() && order[end]->instance->object == first.instance->object &&
           order[end]->level == first.level)
      ++end;
    const GpuPointCloud& points = first.instance->object->points(first.level);
    glBindTextureUnit(3, points.records_texture());
    set_uniform(p, "cell_size", static_cast<float>(2.0 / std::ldexp(1.0, static_cast<int>(first.level))));
    glUniform1i(p.uniform("instance_base"), static_cast<GLint>(k));
    if (points.size() > 0)
      glDrawArraysInstanced(GL_POINTS, 0, static_cast<GLsizei>(points.size()), static_cast<GLsizei>(end - k));
    ++stats.batch_groups;
    k = end;
  }
  end_pass();
  check_gl("batched points pass");
}

FrameImages Renderer::read_back() const {
  const Targets& t = *targets_;
  FrameImages images;
  images.width = t.width;
  images.height = t.height;
  const std::size_t n = images.pixels();
  std::vector<std::uint8_t> colour(n * 4);
  std::vector<float> position(n * 4), normal(n * 4), albedo(n * 4);
  std::vector<std::uint32_t> object(n);
  glGetTextureImage(t.colour, 0, GL_RGBA, GL_UNSIGNED_BYTE, static_cast<GLsizei>(colour.size()), colour.data());
  glGetTextureImage(t.position, 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(position.size() * 4), position.data());
  glGetTextureImage(t.smoothed, 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(normal.size() * 4), normal.data());
  glGetTextureImage(t.albedo, 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(albedo.size() * 4), albedo.data());
  glGetTextureImage(t.object, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, static_cast<GLsizei>(object.size() * 4),
                    object.data());
  check_gl("glGetTextureImage(frame)");
  images.colour.resize(n * 4);
  images.depth.resize(n);
  images.normal.resize(n * 3);
  images.albedo.resize(n * 3);
  images.coverage.resize(n);
  images.object_id.resize(n);
  for (int y = 0; y < t.height; ++y) {
    const std::size_t row_gl = std::size_t(t.height - 1 - y) * t.width;  // GL rows start at the bottom
    for (int x = 0; x < t.width; ++x) {
      const std::size_t src = row_gl + x, dst = std::size_t(y) * t.width + x;
      std::copy_n(&colour[src * 4], 4, &images.colour[dst * 4]);
      const float kind = normal[src * 4 + 3];
      images.coverage[dst] = kind > 0.75f ? 2 : kind > 0.25f ? 1 : 0;
      images.depth[dst] = images.coverage[dst] ? position[src * 4 + 3] : 0.0f;
      std::copy_n(&normal[src * 4], 3, &images.normal[dst * 3]);
      std::copy_n(&albedo[src * 4], 3, &images.albedo[dst * 3]);
      images.object_id[dst] = object[src];
    }
  }
  log_frame_hash(images);
  return images;
}

}  // namespace vxp
