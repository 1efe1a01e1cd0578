#include "vxp/runtime/gpu_lookup_table.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <bit>
#include <set>
#include <tuple>

#include "vxp/formats/error.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/formats/package_reader.h"
#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/shader_program.h"

namespace vxp {

namespace {

// Blocks of this edge (clamped to the page) get one occupancy bit; 4^3 matches bake-lookup's default.
constexpr std::uint32_t kBlockEdge = 4;

// Integer textures are incomplete (texelFetch returns 0) unless both filters are NEAREST.
void use_nearest(GLuint texture) {
  glTextureParameteri(texture, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(texture, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}

// Bricks fill the pool along x, then y, then z, each axis at most the driver's 3D texture size.
void pool_shape(std::uint64_t slots, const std::uint32_t page[3], GLint max_3d, std::uint32_t bricks[3]) {
  bricks[0] = static_cast<std::uint32_t>(std::clamp<std::uint64_t>(slots, 1, max_3d / page[0]));
  bricks[1] =
      static_cast<std::uint32_t>(std::clamp<std::uint64_t>((slots + bricks[0] - 1) / bricks[0], 1, max_3d / page[1]));
  const std::uint64_t layer = std::uint64_t(bricks[0]) * bricks[1];
  bricks[2] = static_cast<std::uint32_t>(std::max<std::uint64_t>(1, (slots + layer - 1) / layer));
}

GLint gl_integer(GLenum name) {
  GLint value = 0;
  glGetIntegerv(name, &value);
  return value;
}

}  // namespace

const char* to_string(LookupBackend backend) {
  switch (backend) {
    case LookupBackend::automatic:
      return "auto";
    case LookupBackend::sparse:
      return "sparse";
    case LookupBackend::paged:
      return "paged";
  }
  return "?";
}

LookupBackend parse_lookup_backend(const std::string& text) {
  if (text == "auto") return LookupBackend::automatic;
  if (text == "sparse") return LookupBackend::sparse;
  if (text == "paged") return LookupBackend::paged;
  throw Error(ErrorKind::usage, "--lookup '" + text + "': expected auto, sparse or paged");
}

DecodedLookup decode_lookup(const PackageReader& reader, std::uint32_t level) {
  const LookupPages pages(reader, level);
  DecodedLookup decoded;
  decoded.level = level;
  decoded.path = reader.path().string();
  decoded.header = pages.header();
  decoded.entries = pages.entries();
  const std::size_t cells_per_page =
      std::size_t(decoded.header.page_size[0]) * decoded.header.page_size[1] * decoded.header.page_size[2];
  decoded.cells.reserve(decoded.entries.size() * cells_per_page);
  for (const PageEntry& entry : decoded.entries) {
    const auto cells = pages.read_page(entry);
    decoded.cells.insert(decoded.cells.end(), cells.begin(), cells.end());
  }
  return decoded;
}

std::uint64_t GpuLookupTable::planned_gpu_bytes(const DecodedLookup& decoded) {
  const auto& h = decoded.header;
  std::uint64_t table = 4, cells_per_page = 1, blocks = 1;
  std::uint32_t page[3];
  for (int a = 0; a < 3; ++a) {
    page[a] = std::max<std::uint32_t>(h.page_size[a], 1);
    table *= std::max<std::uint32_t>(1, (h.grid_cells + page[a] - 1) / page[a]);
    cells_per_page *= page[a];
    blocks *= page[a] >> std::min<std::uint32_t>(std::countr_zero(kBlockEdge), std::countr_zero(page[a]));
  }
  const std::uint64_t slots = decoded.entries.size();
  const std::uint64_t occupancy =
      std::max<std::uint64_t>(slots, 1) * ((blocks + 31) / 32 + (cells_per_page + 31) / 32) * 4;
  std::uint32_t bricks[3];
  pool_shape(slots, page, gl_integer(GL_MAX_3D_TEXTURE_SIZE), bricks);
  return table + occupancy + std::uint64_t(bricks[0]) * bricks[1] * bricks[2] * cells_per_page * 4;
}

GpuLookupTable::GpuLookupTable(const DecodedLookup& decoded, LookupBackend backend)
    : backend_(backend), level_(decoded.level) {
  const std::uint32_t level = decoded.level;
  const bool has_sparse = epoxy_has_gl_extension("GL_ARB_sparse_texture");
  if (backend_ == LookupBackend::automatic) backend_ = has_sparse ? LookupBackend::sparse : LookupBackend::paged;
  if (backend_ == LookupBackend::sparse && !has_sparse)
    throw Error(ErrorKind::environment,
                "--lookup sparse: this OpenGL driver has no GL_ARB_sparse_texture (use --lookup paged or auto)");

  const auto& header = decoded.header;
  grid_cells_ = header.grid_cells;
  for (int a = 0; a < 3; ++a) {
    page_[a] = header.page_size[a];
    page_shift_[a] = static_cast<std::uint32_t>(std::countr_zero(page_[a]));
    block_shift_[a] = std::min<std::uint32_t>(std::countr_zero(kBlockEdge), page_shift_[a]);
    pages_per_axis_[a] = std::max<std::uint32_t>(1, (grid_cells_ + page_[a] - 1) / page_[a]);
  }
  const std::uint32_t blocks =
      (page_[0] >> block_shift_[0]) * (page_[1] >> block_shift_[1]) * (page_[2] >> block_shift_[2]);
  block_words_ = (blocks + 31) / 32;
  const std::uint32_t cells_per_page = page_[0] * page_[1] * page_[2];
  words_per_page_ = block_words_ + (cells_per_page + 31) / 32;
  const auto& entries = decoded.entries;
  const std::uint64_t slots = entries.size();
  const GLint max_3d = gl_integer(GL_MAX_3D_TEXTURE_SIZE);
  for (int a = 0; a < 3; ++a)
    if (pages_per_axis_[a] > static_cast<std::uint32_t>(max_3d))
      throw Error(ErrorKind::environment, decoded.path + ": level " + std::to_string(level) + " has " +
                                              std::to_string(pages_per_axis_[a]) +
                                              " pages along an axis, more than this driver's 3D texture size " +
                                              std::to_string(max_3d) + " (bake the lookup with larger pages)");

  // Page table: slot + 1 of every stored page, 0 elsewhere; the march reads it before any cell.
  std::vector<std::uint32_t> table(std::size_t(pages_per_axis_[0]) * pages_per_axis_[1] * pages_per_axis_[2], 0);
  for (std::size_t s = 0; s < entries.size(); ++s) {
    const auto& p = entries[s].page;
    table[(std::size_t(p[2]) * pages_per_axis_[1] + p[1]) * pages_per_axis_[0] + p[0]] =
        static_cast<std::uint32_t>(s + 1);
  }
  glCreateTextures(GL_TEXTURE_3D, 1, &page_table_);
  use_nearest(page_table_);
  glTextureStorage3D(page_table_, 1, GL_R32UI, pages_per_axis_[0], pages_per_axis_[1], pages_per_axis_[2]);
  glTextureSubImage3D(page_table_, 0, 0, 0, 0, pages_per_axis_[0], pages_per_axis_[1], pages_per_axis_[2],
                      GL_RED_INTEGER, GL_UNSIGNED_INT, table.data());
  check_gl("glTextureSubImage3D(lookup page table)");
  gpu_bytes_ += table.size() * 4;

  const std::uint32_t empty = kEmptyCell;
  if (backend_ == LookupBackend::paged) {
    pool_shape(slots, page_, max_3d, pool_bricks_);
    if (pool_bricks_[2] * page_[2] > static_cast<std::uint32_t>(max_3d))
      throw Error(ErrorKind::environment, decoded.path + ": level " + std::to_string(level) + " has " +
                                              std::to_string(slots) + " pages, more than a " + std::to_string(max_3d) +
                                              "^3 brick pool holds");
    glCreateTextures(GL_TEXTURE_3D, 1, &cells_);
    use_nearest(cells_);
    glTextureStorage3D(cells_, 1, GL_R32UI, pool_bricks_[0] * page_[0], pool_bricks_[1] * page_[1],
                       pool_bricks_[2] * page_[2]);
    check_gl("glTextureStorage3D(lookup brick pool)");
    gpu_bytes_ +=
        std::uint64_t(pool_bricks_[0]) * pool_bricks_[1] * pool_bricks_[2] * page_[0] * page_[1] * page_[2] * 4;
  } else {
    GLint sizes = 0;
    glGetInternalformativ(GL_TEXTURE_3D, GL_R32UI, GL_NUM_VIRTUAL_PAGE_SIZES_ARB, 1, &sizes);
    GLint px = 0, py = 0, pz = 0;
    if (sizes > 0) {
      glGetInternalformativ(GL_TEXTURE_3D, GL_R32UI, GL_VIRTUAL_PAGE_SIZE_X_ARB, 1, &px);
      glGetInternalformativ(GL_TEXTURE_3D, GL_R32UI, GL_VIRTUAL_PAGE_SIZE_Y_ARB, 1, &py);
      glGetInternalformativ(GL_TEXTURE_3D, GL_R32UI, GL_VIRTUAL_PAGE_SIZE_Z_ARB, 1, &pz);
    }
    if (sizes <= 0 || px <= 0 || py <= 0 || pz <= 0)
      throw Error(ErrorKind::environment,
                  "--lookup sparse: the driver reports no virtual page size for R32UI 3D textures");
    driver_page_[0] = px, driver_page_[1] = py, driver_page_[2] = pz;
    const GLint max_sparse = gl_integer(GL_MAX_SPARSE_3D_TEXTURE_SIZE_ARB);
    if (grid_cells_ > static_cast<std::uint32_t>(max_sparse))
      throw Error(ErrorKind::environment, "--lookup sparse: level " + std::to_string(level) + " (" +
                                              std::to_string(grid_cells_) +
                                              "^3) is larger than the driver's sparse 3D limit " +
                                              std::to_string(max_sparse) + " (use --lookup paged)");
    glCreateTextures(GL_TEXTURE_3D, 1, &cells_);
    use_nearest(cells_);
    // A level smaller than one driver page cannot be sparse (sizes must be page multiples): it is a small
    // dense texture, wholly committed, read by the same shader.
    const bool sparse = grid_cells_ % px == 0 && grid_cells_ % py == 0 && grid_cells_ % pz == 0;
    if (sparse) {
      glTextureParameteri(cells_, GL_TEXTURE_SPARSE_ARB, GL_TRUE);
      glTextureParameteri(cells_, GL_VIRTUAL_PAGE_SIZE_INDEX_ARB, 0);
    }
    glTextureStorage3D(cells_, 1, GL_R32UI, grid_cells_, grid_cells_, grid_cells_);
    check_gl("glTextureStorage3D(sparse lookup table)");
    if (!sparse) {
      glClearTexImage(cells_, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, &empty);
      gpu_bytes_ += std::uint64_t(grid_cells_) * grid_cells_ * grid_cells_ * 4;
    } else {
      // Commit every driver page a stored package page touches, once, and clear it to EMPTY: committed
      // texels outside the package page must not read as point 0.
      std::set<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>> committed;
      glBindTexture(GL_TEXTURE_3D, cells_);
      for (const auto& entry : entries) {
        std::uint32_t lo[3], hi[3];
        for (int a = 0; a < 3; ++a) {
          lo[a] = entry.page[a] * page_[a] / driver_page_[a];
          hi[a] = ((entry.page[a] + 1) * page_[a] - 1) / driver_page_[a];
        }
        for (std::uint32_t z = lo[2]; z <= hi[2]; ++z)
          for (std::uint32_t y = lo[1]; y <= hi[1]; ++y)
            for (std::uint32_t x = lo[0]; x <= hi[0]; ++x) {
              if (!committed.insert({x, y, z}).second) continue;
              glTexPageCommitmentARB(GL_TEXTURE_3D, 0, x * px, y * py, z * pz, px, py, pz, GL_TRUE);
              glClearTexSubImage(cells_, 0, x * px, y * py, z * pz, px, py, pz, GL_RED_INTEGER, GL_UNSIGNED_INT,
                                 &empty);
            }
      }
      glBindTexture(GL_TEXTURE_3D, 0);
      check_gl("glTexPageCommitmentARB(lookup table)");
      driver_pages_committed_ = committed.size();
      gpu_bytes_ += committed.size() * std::uint64_t(px) * py * pz * 4;
    }
  }

  // Upload every stored page, and its block and cell bits computed from the cells just decoded (the
  // package's coarse_occupancy holds the same block bits; deriving them here costs one pass over a page
  // that is decoded anyway, and the cell bits are not stored).
  std::vector<std::uint32_t> occupancy(std::max<std::uint64_t>(slots, 1) * words_per_page_, 0);
  const std::uint32_t bx = page_[0] >> block_shift_[0], by = page_[1] >> block_shift_[1];
  for (std::size_t s = 0; s < entries.size(); ++s) {
    const auto& entry = entries[s];
    const std::uint32_t* cells = decoded.cells.data() + s * std::size_t(cells_per_page);
    for (std::uint32_t z = 0; z < page_[2]; ++z)
      for (std::uint32_t y = 0; y < page_[1]; ++y)
        for (std::uint32_t x = 0; x < page_[0]; ++x)
          if (const std::size_t c = (std::size_t(z) * page_[1] + y) * page_[0] + x; cells[c] != kEmptyCell) {
            const std::uint32_t bit =
                ((z >> block_shift_[2]) * by + (y >> block_shift_[1])) * bx + (x >> block_shift_[0]);
            occupancy[s * words_per_page_ + bit / 32] |= 1u << (bit % 32);
            occupancy[s * words_per_page_ + block_words_ + c / 32] |= 1u << (c % 32);
          }
    std::uint32_t at[3];
    if (backend_ == LookupBackend::paged) {
      at[0] = std::uint32_t(s % pool_bricks_[0]) * page_[0];
      at[1] = std::uint32_t((s / pool_bricks_[0]) % pool_bricks_[1]) * page_[1];
      at[2] = std::uint32_t(s / (std::uint64_t(pool_bricks_[0]) * pool_bricks_[1])) * page_[2];
    } else {
      for (int a = 0; a < 3; ++a) at[a] = entry.page[a] * page_[a];
    }
    glTextureSubImage3D(cells_, 0, at[0], at[1], at[2], page_[0], page_[1], page_[2], GL_RED_INTEGER, GL_UNSIGNED_INT,
                        cells);
  }
  check_gl("glTextureSubImage3D(lookup pages)");
  pages_resident_ = slots;
  glCreateBuffers(1, &occupancy_);
  glNamedBufferStorage(occupancy_, static_cast<GLsizeiptr>(occupancy.size() * 4), occupancy.data(), 0);
  check_gl("glNamedBufferStorage(lookup block occupancy)");
  gpu_bytes_ += occupancy.size() * 4;
}

GpuLookupTable::~GpuLookupTable() {
  const GLuint textures[2] = {page_table_, cells_};
  glDeleteTextures(2, textures);
  glDeleteBuffers(1, &occupancy_);
}

std::vector<std::string> GpuLookupTable::shader_defines() const {
  if (backend_ == LookupBackend::sparse) return {"LOOKUP_SPARSE"};
  return {};
}

void GpuLookupTable::bind(const ShaderProgram& program) const {
  glBindTextureUnit(4, page_table_);
  glBindTextureUnit(5, cells_);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, occupancy_);
  glUniform1i(program.uniform("lookup_grid_cells"), static_cast<GLint>(grid_cells_));
  glUniform3i(program.uniform("lookup_page_shift"), page_shift_[0], page_shift_[1], page_shift_[2]);
  glUniform3i(program.uniform("lookup_block_shift"), block_shift_[0], block_shift_[1], block_shift_[2]);
  glUniform3i(program.uniform("lookup_blocks_per_page"), page_[0] >> block_shift_[0], page_[1] >> block_shift_[1],
              page_[2] >> block_shift_[2]);
  glUniform1i(program.uniform("lookup_words_per_page"), static_cast<GLint>(words_per_page_));
  glUniform1i(program.uniform("lookup_block_words"), static_cast<GLint>(block_words_));
  glUniform2i(program.uniform("lookup_pool_bricks"), pool_bricks_[0], pool_bricks_[1]);
}

std::uint32_t GpuLookupTable::read_cell(std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
  const std::uint32_t p[3] = {x >> page_shift_[0], y >> page_shift_[1], z >> page_shift_[2]};
  std::uint32_t slot = 0;
  glGetTextureSubImage(page_table_, 0, p[0], p[1], p[2], 1, 1, 1, GL_RED_INTEGER, GL_UNSIGNED_INT, 4, &slot);
  if (slot == 0) return kEmptyCell;
  std::uint32_t at[3] = {x, y, z};
  if (backend_ == LookupBackend::paged) {
    const std::uint32_t s = slot - 1;
    at[0] = (s % pool_bricks_[0]) * page_[0] + (x & (page_[0] - 1));
    at[1] = ((s / pool_bricks_[0]) % pool_bricks_[1]) * page_[1] + (y & (page_[1] - 1));
    at[2] = (s / (pool_bricks_[0] * pool_bricks_[1])) * page_[2] + (z & (page_[2] - 1));
  }
  std::uint32_t id = 0;
  glGetTextureSubImage(cells_, 0, at[0], at[1], at[2], 1, 1, 1, GL_RED_INTEGER, GL_UNSIGNED_INT, 4, &id);
  check_gl("glGetTextureSubImage(lookup cell)");
  return id;
}

}  // namespace vxp
