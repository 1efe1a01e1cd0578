#include "frame_targets.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <span>
#include <string>

#include "gpu_contracts.h"
#include "vxp/formats/codec.h"
#include "vxp/formats/error.h"
#include "vxp/runtime/gl_check.h"

namespace vxp {

namespace {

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

GLuint make_buffer(std::uint64_t bytes, GLbitfield flags) {
  GLuint buffer = 0;
  glCreateBuffers(1, &buffer);
  if (bytes) glNamedBufferStorage(buffer, GLsizeiptr(bytes), nullptr, flags);
  return buffer;
}

// VXP_FRAME_HASH_LOG=FILE appends one line per frame read back: the process's command line, the frame's number
// in the process and a checksum of every image. Running the render suites with it before and after a change that
// must not change any frame (a refactor) and comparing the files shows that every frame is bit-identical.
void log_frame_hash(const FrameImages& images) {
  static const char* path = std::getenv("VXP_FRAME_HASH_LOG");
  static int frame = 0;
  if (!path) return;
  auto hash = [](const auto& v) {
    return static_cast<unsigned long long>(checksum(std::as_bytes(std::span(v.data(), v.size()))));
  };
  std::string command;
  if (FILE* f = std::fopen("/proc/self/cmdline", "rb")) {
    for (int c; (c = std::fgetc(f)) != EOF;) command += c ? char(c) : ' ';
    std::fclose(f);
  }
  if (FILE* log = std::fopen(path, "a")) {
    std::fprintf(log, "%s #%d %dx%d %016llx %016llx %016llx %016llx %016llx %016llx\n", command.c_str(), frame++,
                 images.width, images.height, hash(images.colour), hash(images.depth), hash(images.normal),
                 hash(images.albedo), hash(images.coverage), hash(images.object_id));
    std::fclose(log);
  }
}

}  // namespace

AppendedBits::~AppendedBits() { glDeleteBuffers(1, &buffer); }

void AppendedBits::clear(std::uint64_t bits) {
  const std::uint64_t needed = std::max<std::uint64_t>((bits + 31) / 32, 1);
  if (needed > words) {
    glDeleteBuffers(1, &buffer);
    buffer = make_buffer(needed * 4, GL_DYNAMIC_STORAGE_BIT);
    words = needed;
  }
  const std::uint32_t zero = 0;
  glClearNamedBufferSubData(buffer, GL_R32UI, 0, GLsizeiptr(needed * 4), GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
}

FrameTargets::FrameTargets(int w, int h) : width(w), height(h) {
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  llvmpipe = renderer && std::strstr(renderer, "llvmpipe");
  GLfloat sizes[2] = {1, 1};
  glGetFloatv(GL_POINT_SIZE_RANGE, sizes);
  max_point_size = sizes[1];
  albedo = make_texture(GL_RGBA16F, w, h);
  position = make_texture(GL_RGBA32F, w, h);
  normal = make_texture(GL_RGBA16F, w, h);
  object = make_texture(GL_R32UI, w, h);
  smoothing = make_texture(GL_RG32F, w, h);
  material = make_texture(GL_R32UI, w, h);
  smoothed = make_texture(GL_RGBA16F, w, h);
  depth_stencil = make_texture(GL_DEPTH32F_STENCIL8, w, h);
  colour = make_texture(GL_RGBA8, w, h);
  proxy_span = make_texture(GL_RGBA32F, w, h);
  proxy_instance = make_texture(GL_R32UI, w, h);
  gbuffer_fbo = make_framebuffer({albedo, position, normal, object, smoothing, material}, depth_stencil,
                                 GL_DEPTH_STENCIL_ATTACHMENT);
  smooth_fbo = make_framebuffer({smoothed}, depth_stencil, GL_DEPTH_STENCIL_ATTACHMENT);
  shade_fbo = make_framebuffer({colour}, 0, 0);
  prepass_fbo = make_framebuffer({proxy_span, proxy_instance}, 0, 0);
  const std::uint64_t pixels = std::uint64_t(w) * h;
  ssbvb = make_buffer(pixels * SLOT_BYTES, GL_DYNAMIC_STORAGE_BIT);
  filled_pixels = make_buffer(pixels * 4, 0);
  march_stats = make_buffer(MARCH_STATS_BYTES, GL_DYNAMIC_STORAGE_BIT);
  tiles_x = (w + 7) / 8;
  tiles_y = (h + 7) / 8;
  const std::uint64_t screen_tiles = std::uint64_t(tiles_x) * tiles_y;
  proxy_tiles = make_buffer(screen_tiles * 4, GL_DYNAMIC_STORAGE_BIT);
  hit_tiles = make_buffer(screen_tiles * 4, GL_DYNAMIC_STORAGE_BIT);
  drawn_tiles = make_buffer(screen_tiles * 4, GL_DYNAMIC_STORAGE_BIT);
  const std::uint32_t zero = 0;
  for (GLuint b : {proxy_tiles, hit_tiles, drawn_tiles})
    glClearNamedBufferData(b, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
  billboard_stats = make_buffer(4, GL_DYNAMIC_STORAGE_BIT);
  // Per-frame buffers: refilled with glNamedBufferData, so not immutable storage.
  instances = make_buffer(0, 0);
  instance_seen = make_buffer(0, 0);
  tiles = make_buffer(0, 0);
  draws = make_buffer(0, 0);
  materials = make_buffer(0, 0);
  glCreateVertexArrays(1, &empty_vertex_array);
  check_gl("render targets");
}

FrameTargets::~FrameTargets() {
  const GLuint textures[] = {albedo,   position, normal,     object,         smoothing,    material,
                             smoothed, colour,   proxy_span, proxy_instance, depth_stencil};
  glDeleteTextures(std::size(textures), textures);
  const GLuint fbos[] = {gbuffer_fbo, smooth_fbo, shade_fbo, prepass_fbo};
  glDeleteFramebuffers(std::size(fbos), fbos);
  const GLuint buffers[] = {ssbvb, filled_pixels, march_stats, billboard_stats, instances,   instance_seen,
                            tiles, draws,         proxy_tiles, hit_tiles,       drawn_tiles, materials};
  glDeleteBuffers(std::size(buffers), buffers);
  glDeleteVertexArrays(1, &empty_vertex_array);
}

void FrameTargets::fill(unsigned buffer, const void* data, std::size_t bytes) {
  glNamedBufferData(buffer, GLsizeiptr(std::max<std::size_t>(bytes, 16)), nullptr, GL_STREAM_DRAW);
  if (bytes) glNamedBufferSubData(buffer, 0, GLsizeiptr(bytes), data);
}

std::uint64_t FrameTargets::bytes() const {
  // 8+16+8+4+8+4+8+8+4 bytes of G-buffer, smoothing and colour targets a pixel, 8+4 of pre-pass targets, a slot and
  // a filled-list entry; three words a tile.
  return std::uint64_t(width) * height * (8 + 16 + 8 + 4 + 8 + 4 + 8 + 8 + 4 + 8 + 4 + SLOT_BYTES + 4) +
         std::uint64_t(tiles_x) * tiles_y * 12 + appended.bytes();
}

FrameImages FrameTargets::read() const {
  FrameImages images;
  images.width = width;
  images.height = height;
  const std::size_t n = images.pixels();
  std::vector<std::uint8_t> rgba(n * 4);
  std::vector<float> positions(n * 4), normals(n * 4), gbuffer_normals(n * 4), albedos(n * 4);
  std::vector<std::uint32_t> objects(n);
  glGetTextureImage(colour, 0, GL_RGBA, GL_UNSIGNED_BYTE, static_cast<GLsizei>(rgba.size()), rgba.data());
  glGetTextureImage(position, 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(positions.size() * 4), positions.data());
  // The smoothing pass writes only the tiles the G-buffer got anything in, so elsewhere the smoothed normals are
  // an earlier frame's: which pixels hold what is read from the G-buffer's own normals, cleared every frame.
  glGetTextureImage(smoothed, 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(normals.size() * 4), normals.data());
  glGetTextureImage(normal, 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(gbuffer_normals.size() * 4),
                    gbuffer_normals.data());
  glGetTextureImage(albedo, 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(albedos.size() * 4), albedos.data());
  glGetTextureImage(object, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, static_cast<GLsizei>(objects.size() * 4),
                    objects.data());
  check_gl("glGetTextureImage(frame)");
  images.colour.resize(n * 4);
  images.depth.resize(n);
  images.normal.resize(n * 3);
  images.albedo.resize(n * 3);
  images.coverage.resize(n);
  images.object_id.resize(n);
  for (int y = 0; y < height; ++y) {
    const std::size_t row_gl = std::size_t(height - 1 - y) * width;  // GL rows start at the bottom
    for (int x = 0; x < width; ++x) {
      const std::size_t src = row_gl + x, dst = std::size_t(y) * width + x;
      std::copy_n(&rgba[src * 4], 4, &images.colour[dst * 4]);
      const float kind = gbuffer_normals[src * 4 + 3];
      images.coverage[dst] = kind > 0.75f ? 2 : kind > 0.25f ? 1 : 0;
      images.depth[dst] = images.coverage[dst] ? positions[src * 4 + 3] : 0.0f;
      std::copy_n(images.coverage[dst] ? &normals[src * 4] : &gbuffer_normals[src * 4], 3, &images.normal[dst * 3]);
      std::copy_n(&albedos[src * 4], 3, &images.albedo[dst * 3]);
      images.object_id[dst] = objects[src];
    }
  }
  log_frame_hash(images);
  return images;
}

}  // namespace vxp
