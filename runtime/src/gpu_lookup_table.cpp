#include "vxp/runtime/gpu_lookup_table.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <bit>
#include <set>
#include <tuple>

#include "gpu_contracts.h"
#include "named_values.h"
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

namespace {
constexpr NameTable<LookupBackend, 3> kBackendNames{
    {{LookupBackend::automatic, "auto"}, {LookupBackend::sparse, "sparse"}, {LookupBackend::paged, "paged"}}};
}  // namespace

const char* to_string(LookupBackend backend) { return name_of(kBackendNames, backend); }
LookupBackend parse_lookup_backend(const std::string& text) {
  return parse_named(kBackendNames, text, "lookup back end");
}

namespace {
DecodedLookup directory_of(const PackageReader& reader, const LookupPages& pages, std::uint32_t level) {
  DecodedLookup decoded;
  decoded.level = level;
  decoded.path = reader.path().string();
  decoded.header = pages.header();
  decoded.entries = pages.entries();
  return decoded;
}
}  // namespace

DecodedLookup decode_lookup(const PackageReader& reader, std::uint32_t level) {
  const LookupPages pages(reader, level);
  DecodedLookup decoded = directory_of(reader, pages, level);
  const std::size_t cells_per_page =
      std::size_t(decoded.header.page_size[0]) * decoded.header.page_size[1] * decoded.header.page_size[2];
  decoded.cells.reserve(decoded.entries.size() * cells_per_page);
  for (const PageEntry& entry : decoded.entries) {
    const auto cells = pages.read_page(entry);
    decoded.cells.insert(decoded.cells.end(), cells.begin(), cells.end());
  }
  return decoded;
}

DecodedLookup decode_lookup_directory(const PackageReader& reader, std::uint32_t level) {
  return directory_of(reader, LookupPages(reader, level), level);
}

std::uint64_t GpuLookupTable::planned_gpu_bytes(const DecodedLookup& directory) {
  return planned_gpu_bytes(directory, directory.entries.size());
}

std::uint64_t GpuLookupTable::planned_gpu_bytes(const DecodedLookup& directory, std::uint64_t pages) {
  const auto& h = directory.header;
  std::uint64_t table = 4, cells_per_page = 1, blocks = 1;
  std::uint32_t page[3];
  for (int a = 0; a < 3; ++a) {
    page[a] = std::max<std::uint32_t>(h.page_size[a], 1);
    table *= std::max<std::uint32_t>(1, (h.grid_cells + page[a] - 1) / page[a]);
    cells_per_page *= page[a];
    blocks *= page[a] >> std::min<std::uint32_t>(std::countr_zero(kBlockEdge), std::countr_zero(page[a]));
  }
  std::uint32_t bricks[3];
  pool_shape(pages, page, gl_integer(GL_MAX_3D_TEXTURE_SIZE), bricks);
  const std::uint64_t slots = std::uint64_t(bricks[0]) * bricks[1] * bricks[2];
  const std::uint64_t occupancy = slots * ((blocks + 31) / 32 + (cells_per_page + 31) / 32) * 4;
  return table + occupancy + slots * cells_per_page * 4;
}

std::unique_ptr<GpuLookupTable> GpuLookupTable::without_pages(const DecodedLookup& directory, LookupBackend backend) {
  return std::unique_ptr<GpuLookupTable>(new GpuLookupTable(directory, backend, false));
}

GpuLookupTable::GpuLookupTable(const DecodedLookup& decoded, LookupBackend backend)
    : GpuLookupTable(decoded, backend, true) {}

GpuLookupTable::GpuLookupTable(const DecodedLookup& decoded, LookupBackend backend, bool upload_all)
    : backend_(backend), level_(decoded.level), path_(decoded.path) {
  const std::uint32_t level = decoded.level;
  const bool has_sparse = epoxy_has_gl_extension("GL_ARB_sparse_texture");
  if (backend_ == LookupBackend::automatic) backend_ = has_sparse ? LookupBackend::sparse : LookupBackend::paged;
  if (backend_ == LookupBackend::sparse && !has_sparse)
    throw Error(ErrorKind::environment,
                "the sparse lookup back end: this OpenGL driver has no GL_ARB_sparse_texture (use the paged back end)");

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
  words_per_page_ = block_words_ + (page_[0] * page_[1] * page_[2] + 31) / 32;
  for (const PageEntry& entry : decoded.entries) pages_.push_back({entry.page[0], entry.page[1], entry.page[2]});
  slot_of_entry_.assign(pages_.size(), 0);
  max_3d_ = static_cast<std::uint32_t>(gl_integer(GL_MAX_3D_TEXTURE_SIZE));
  for (int a = 0; a < 3; ++a)
    if (pages_per_axis_[a] > max_3d_)
      throw Error(ErrorKind::environment, decoded.path + ": level " + std::to_string(level) + " has " +
                                              std::to_string(pages_per_axis_[a]) +
                                              " pages along an axis, more than this driver's 3D texture size " +
                                              std::to_string(max_3d_) + " (bake the lookup with larger pages)");

  // Page table: slot + 1 of every resident page, 0 elsewhere; the march reads it before any cell.
  glCreateTextures(GL_TEXTURE_3D, 1, &page_table_);
  use_nearest(page_table_);
  glTextureStorage3D(page_table_, 1, GL_R32UI, pages_per_axis_[0], pages_per_axis_[1], pages_per_axis_[2]);
  const std::uint32_t zero = 0;
  glClearTexImage(page_table_, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
  check_gl("glTextureStorage3D(lookup page table)");

  if (backend_ == LookupBackend::sparse) {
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
                  "the sparse lookup back end: the driver reports no virtual page size for R32UI 3D textures");
    driver_page_[0] = px, driver_page_[1] = py, driver_page_[2] = pz;
    const GLint max_sparse = gl_integer(GL_MAX_SPARSE_3D_TEXTURE_SIZE_ARB);
    if (grid_cells_ > static_cast<std::uint32_t>(max_sparse))
      throw Error(ErrorKind::environment, "the sparse lookup back end: level " + std::to_string(level) + " (" +
                                              std::to_string(grid_cells_) +
                                              "^3) is larger than the driver's sparse 3D limit " +
                                              std::to_string(max_sparse) + " (use the paged back end)");
    glCreateTextures(GL_TEXTURE_3D, 1, &cells_);
    use_nearest(cells_);
    // A level smaller than one driver page cannot be sparse (sizes must be page multiples): it is a small
    // dense texture, wholly committed, read by the same shader.
    commits_pages_ = grid_cells_ % px == 0 && grid_cells_ % py == 0 && grid_cells_ % pz == 0;
    if (commits_pages_) {
      glTextureParameteri(cells_, GL_TEXTURE_SPARSE_ARB, GL_TRUE);
      glTextureParameteri(cells_, GL_VIRTUAL_PAGE_SIZE_INDEX_ARB, 0);
    }
    glTextureStorage3D(cells_, 1, GL_R32UI, grid_cells_, grid_cells_, grid_cells_);
    check_gl("glTextureStorage3D(sparse lookup table)");
    if (!commits_pages_) {
      const std::uint32_t empty = kEmptyCell;
      glClearTexImage(cells_, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, &empty);
    }
  }
  repack(0);
  gpu_bytes_ = allocated_bytes();
  if (upload_all) {
    std::vector<std::uint32_t> all(pages_.size());
    for (std::size_t e = 0; e < all.size(); ++e) all[e] = static_cast<std::uint32_t>(e);
    update_pages({}, all, decoded.cells);
  }
}

bool GpuLookupTable::repack(std::uint32_t pages) {
  std::uint32_t bricks[3];
  pool_shape(pages, page_, static_cast<GLint>(max_3d_), bricks);
  if (slots_ > 0 && std::equal(bricks, bricks + 3, pool_bricks_)) return false;  // the same box of slots
  const std::uint32_t slots = bricks[0] * bricks[1] * bricks[2];
  GLuint pool = 0;
  if (backend_ == LookupBackend::paged) {
    if (bricks[2] * page_[2] > max_3d_)
      throw Error(ErrorKind::environment, path_ + ": level " + std::to_string(level_) + ": " + std::to_string(pages) +
                                              " pages, more than a " + std::to_string(max_3d_) + "^3 brick pool holds");
    glCreateTextures(GL_TEXTURE_3D, 1, &pool);
    use_nearest(pool);
    glTextureStorage3D(pool, 1, GL_R32UI, bricks[0] * page_[0], bricks[1] * page_[1], bricks[2] * page_[2]);
    check_gl("glTextureStorage3D(lookup brick pool)");
  }
  GLuint occupancy = 0;
  glCreateBuffers(1, &occupancy);
  glNamedBufferStorage(occupancy, GLsizeiptr(slots) * words_per_page_ * 4, nullptr, GL_DYNAMIC_STORAGE_BIT);
  check_gl("glNamedBufferStorage(lookup occupancy)");

  // Where the old slots lie in the new box as they did in the old one (the rows or layers only grew or shrank)
  // and every resident slot is in it, the pages keep their slots and move in one copy; otherwise each moves
  // to the rank of its slot among the resident ones.
  const bool same_rows =
      bricks[0] == pool_bricks_[0] && (bricks[1] == pool_bricks_[1] || (bricks[2] == 1 && pool_bricks_[2] == 1));
  const bool slots_fit =
      std::all_of(slot_of_entry_.begin(), slot_of_entry_.end(), [&](std::uint32_t slot) { return slot <= slots; });
  const bool keep_slots = slots_ > 0 && same_rows && slots_fit;
  if (keep_slots) {
    glCopyNamedBufferSubData(occupancy_, occupancy, 0, 0, GLsizeiptr(std::min(slots, slots_)) * words_per_page_ * 4);
    if (backend_ == LookupBackend::paged)
      glCopyImageSubData(cells_, GL_TEXTURE_3D, 0, 0, 0, 0, pool, GL_TEXTURE_3D, 0, 0, 0, 0, bricks[0] * page_[0],
                         std::min(bricks[1], pool_bricks_[1]) * page_[1],
                         std::min(bricks[2], pool_bricks_[2]) * page_[2]);
  } else {
    std::vector<std::uint32_t> entry_of_slot(slots_, UINT32_MAX);
    for (std::uint32_t e = 0; e < slot_of_entry_.size(); ++e)
      if (slot_of_entry_[e] != 0) entry_of_slot[slot_of_entry_[e] - 1] = e;
    std::uint32_t next = 0;
    for (std::uint32_t old = 0; old < slots_; ++old) {
      const std::uint32_t e = entry_of_slot[old];
      if (e == UINT32_MAX) continue;
      if (next >= slots) throw Error(ErrorKind::usage, "GpuLookupTable::repack: fewer slots than resident pages");
      glCopyNamedBufferSubData(occupancy_, occupancy, GLintptr(old) * words_per_page_ * 4,
                               GLintptr(next) * words_per_page_ * 4, GLsizeiptr(words_per_page_) * 4);
      if (backend_ == LookupBackend::paged) {
        const auto at = [&](std::uint32_t s, const std::uint32_t b[3], int a) {
          const std::uint32_t coordinate = a == 0 ? s % b[0] : a == 1 ? (s / b[0]) % b[1] : s / (b[0] * b[1]);
          return static_cast<GLint>(coordinate * page_[a]);
        };
        glCopyImageSubData(cells_, GL_TEXTURE_3D, 0, at(old, pool_bricks_, 0), at(old, pool_bricks_, 1),
                           at(old, pool_bricks_, 2), pool, GL_TEXTURE_3D, 0, at(next, bricks, 0), at(next, bricks, 1),
                           at(next, bricks, 2), page_[0], page_[1], page_[2]);
      }
      slot_of_entry_[e] = ++next;
    }
  }
  check_gl("lookup pool repack");
  glDeleteBuffers(1, &occupancy_);
  occupancy_ = occupancy;
  if (backend_ == LookupBackend::paged) {
    glDeleteTextures(1, &cells_);
    cells_ = pool;
  }
  for (int a = 0; a < 3; ++a) pool_bricks_[a] = bricks[a];
  slots_ = slots;
  return !keep_slots;
}

void GpuLookupTable::update_pages(std::span<const std::uint32_t> evict, std::span<const std::uint32_t> upload,
                                  std::span<const std::uint32_t> cells) {
  const std::size_t cells_per_page = std::size_t(page_[0]) * page_[1] * page_[2];
  if (cells.size() != upload.size() * cells_per_page)
    throw Error(ErrorKind::usage, path_ + ": level " + std::to_string(level_) + ": " + std::to_string(upload.size()) +
                                      " pages to upload with " + std::to_string(cells.size()) + " cells");
  for (std::span<const std::uint32_t> list : {evict, upload})
    for (std::uint32_t e : list)
      if (e >= pages_.size())
        throw Error(ErrorKind::usage, path_ + ": level " + std::to_string(level_) + " has no page " +
                                          std::to_string(e) + " (it stores " + std::to_string(pages_.size()) + ")");

  // The driver pages a package page lies in (sparse back end).
  const auto driver_pages = [&](std::uint32_t e, auto&& visit) {
    std::uint32_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = pages_[e][a] * page_[a] / driver_page_[a];
      hi[a] = ((pages_[e][a] + 1) * page_[a] - 1) / driver_page_[a];
    }
    for (std::uint32_t z = lo[2]; z <= hi[2]; ++z)
      for (std::uint32_t y = lo[1]; y <= hi[1]; ++y)
        for (std::uint32_t x = lo[0]; x <= hi[0]; ++x) visit(x, y, z);
  };
  const GLint dx = GLint(driver_page_[0]), dy = GLint(driver_page_[1]), dz = GLint(driver_page_[2]);

  // glTexPageCommitmentARB works on the texture bound to the active unit's target.
  if (commits_pages_) glBindTexture(GL_TEXTURE_3D, cells_);
  std::uint64_t resident = pages_resident_;
  for (std::uint32_t e : evict) {
    if (slot_of_entry_[e] == 0) continue;
    slot_of_entry_[e] = 0;
    --resident;
    if (commits_pages_)
      driver_pages(e, [&](std::uint32_t x, std::uint32_t y, std::uint32_t z) {
        if (--driver_page_refs_[{x, y, z}] > 0) return;
        driver_page_refs_.erase({x, y, z});
        glTexPageCommitmentARB(GL_TEXTURE_3D, 0, GLint(x) * dx, GLint(y) * dy, GLint(z) * dz, dx, dy, dz, GL_FALSE);
      });
  }
  std::vector<std::size_t> fresh;  // positions in `upload` of the pages not resident yet
  std::vector<bool> chosen(pages_.size(), false);
  for (std::size_t i = 0; i < upload.size(); ++i)
    if (slot_of_entry_[upload[i]] == 0 && !chosen[upload[i]]) {
      chosen[upload[i]] = true;
      fresh.push_back(i);
    }
  const bool moved = repack(static_cast<std::uint32_t>(resident + fresh.size()));
  std::vector<bool> taken(slots_, false);
  for (std::uint32_t slot : slot_of_entry_)
    if (slot != 0) taken[slot - 1] = true;
  std::uint32_t free_slot = 0;

  // New pages take free slots, with their block and cell bits computed from the cells (the package's
  // coarse_occupancy holds the same block bits; deriving them costs one pass over a page decoded anyway,
  // and the cell bits are not stored).
  const std::uint32_t bx = page_[0] >> block_shift_[0], by = page_[1] >> block_shift_[1];
  const std::uint32_t empty = kEmptyCell;
  std::vector<std::uint32_t> words(words_per_page_);
  for (std::size_t i : fresh) {
    const std::uint32_t e = upload[i];
    while (taken[free_slot]) ++free_slot;
    const std::uint32_t slot = free_slot;
    taken[slot] = true;
    ++resident;
    const std::uint32_t* page = cells.data() + i * cells_per_page;
    std::fill(words.begin(), words.end(), 0u);
    for (std::uint32_t z = 0; z < page_[2]; ++z)
      for (std::uint32_t y = 0; y < page_[1]; ++y)
        for (std::uint32_t x = 0; x < page_[0]; ++x)
          if (const std::size_t c = (std::size_t(z) * page_[1] + y) * page_[0] + x; page[c] != kEmptyCell) {
            const std::uint32_t bit =
                ((z >> block_shift_[2]) * by + (y >> block_shift_[1])) * bx + (x >> block_shift_[0]);
            words[bit / 32] |= 1u << (bit % 32);
            words[block_words_ + c / 32] |= 1u << (c % 32);
          }
    glNamedBufferSubData(occupancy_, GLintptr(slot) * words_per_page_ * 4, GLsizeiptr(words_per_page_) * 4,
                         words.data());
    std::uint32_t at[3];
    if (backend_ == LookupBackend::paged) {
      at[0] = (slot % pool_bricks_[0]) * page_[0];
      at[1] = ((slot / pool_bricks_[0]) % pool_bricks_[1]) * page_[1];
      at[2] = (slot / (pool_bricks_[0] * pool_bricks_[1])) * page_[2];
    } else {
      for (int a = 0; a < 3; ++a) at[a] = pages_[e][a] * page_[a];
      // Commit the driver pages this page touches that no resident page holds yet, cleared to EMPTY:
      // committed texels outside the package page must not read as point 0.
      if (commits_pages_)
        driver_pages(e, [&](std::uint32_t x, std::uint32_t y, std::uint32_t z) {
          if (driver_page_refs_[{x, y, z}]++ > 0) return;
          glTexPageCommitmentARB(GL_TEXTURE_3D, 0, GLint(x) * dx, GLint(y) * dy, GLint(z) * dz, dx, dy, dz, GL_TRUE);
          glClearTexSubImage(cells_, 0, GLint(x) * dx, GLint(y) * dy, GLint(z) * dz, dx, dy, dz, GL_RED_INTEGER,
                             GL_UNSIGNED_INT, &empty);
        });
    }
    glTextureSubImage3D(cells_, 0, at[0], at[1], at[2], page_[0], page_[1], page_[2], GL_RED_INTEGER, GL_UNSIGNED_INT,
                        page);
    slot_of_entry_[e] = slot + 1;
  }
  if (commits_pages_) glBindTexture(GL_TEXTURE_3D, 0);
  check_gl("lookup page upload");
  pages_resident_ = resident;
  driver_pages_committed_ = driver_page_refs_.size();

  // The page table: whole after a repack moved slots, else only the texels of the pages evicted or uploaded
  // (at level 11 with 16^3 pages the whole table is 8 MiB).
  if (moved) {
    std::vector<std::uint32_t> table(std::size_t(pages_per_axis_[0]) * pages_per_axis_[1] * pages_per_axis_[2], 0);
    for (std::uint32_t e = 0; e < pages_.size(); ++e) {
      const auto& p = pages_[e];
      table[(std::size_t(p[2]) * pages_per_axis_[1] + p[1]) * pages_per_axis_[0] + p[0]] = slot_of_entry_[e];
    }
    glTextureSubImage3D(page_table_, 0, 0, 0, 0, pages_per_axis_[0], pages_per_axis_[1], pages_per_axis_[2],
                        GL_RED_INTEGER, GL_UNSIGNED_INT, table.data());
  } else {
    for (std::span<const std::uint32_t> list : {evict, upload})
      for (std::uint32_t e : list) {
        const auto& p = pages_[e];
        glTextureSubImage3D(page_table_, 0, p[0], p[1], p[2], 1, 1, 1, GL_RED_INTEGER, GL_UNSIGNED_INT,
                            &slot_of_entry_[e]);
      }
  }
  check_gl("glTextureSubImage3D(lookup page table)");
  gpu_bytes_ = allocated_bytes();
}

std::uint64_t GpuLookupTable::allocated_bytes() const {
  const std::uint64_t cells_per_page = std::uint64_t(page_[0]) * page_[1] * page_[2];
  std::uint64_t bytes = std::uint64_t(pages_per_axis_[0]) * pages_per_axis_[1] * pages_per_axis_[2] * 4 +
                        std::uint64_t(slots_) * words_per_page_ * 4;
  if (backend_ == LookupBackend::paged)
    bytes += std::uint64_t(pool_bricks_[0]) * pool_bricks_[1] * pool_bricks_[2] * cells_per_page * 4;
  else if (commits_pages_)
    bytes += driver_pages_committed_ * std::uint64_t(driver_page_[0]) * driver_page_[1] * driver_page_[2] * 4;
  else
    bytes += std::uint64_t(grid_cells_) * grid_cells_ * grid_cells_ * 4;
  return bytes;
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
  glBindTextureUnit(UNIT_LOOKUP_PAGE_TABLE, page_table_);
  glBindTextureUnit(UNIT_LOOKUP_CELLS, cells_);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_LOOKUP_OCCUPANCY, occupancy_);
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
