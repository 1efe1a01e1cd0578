#include "vxp/runtime/gpu_lookup_table.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <bit>

#include "gpu_contracts.h"
#include "named_values.h"
#include "sparse_commit_plan.h"
#include "vxp/formats/error.h"
#include "vxp/formats/package_reader.h"
#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/shader_program.h"

namespace vxp {

namespace {

constexpr NameTable<LookupBackend, 3> kBackendNames{
    {{LookupBackend::automatic, "auto"}, {LookupBackend::sparse, "sparse"}, {LookupBackend::paged, "paged"}}};

constexpr std::uint32_t kBlockCells = LOOKUP_BLOCK_CELLS;  // 4^3, a Morton run of 64 cells
constexpr std::uint32_t kBlockWords = 3;                   // paged pool: cells (2 words) and first point
constexpr std::uint32_t kNoSlot = 0xFFFFFFFFu;

GLint gl_integer(GLenum name) {
  GLint value = 0;
  glGetIntegerv(name, &value);
  return value;
}

// Integer textures are incomplete (texelFetch returns 0) unless both filters are NEAREST.
void use_nearest(GLuint texture) {
  glTextureParameteri(texture, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(texture, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}

// A buffer holding `words` (at least one), immutable.
GLuint make_buffer(const std::vector<std::uint32_t>& words) {
  GLuint buffer = 0;
  glCreateBuffers(1, &buffer);
  const std::uint32_t none = 0;
  glNamedBufferStorage(buffer, GLsizeiptr(std::max<std::size_t>(words.size(), 1) * 4),
                       words.empty() ? &none : words.data(), GL_DYNAMIC_STORAGE_BIT);
  return buffer;
}

// A page's blocks: Morton runs of 64 cells, or one block for a page of fewer cells (a level of less than 4^3).
std::uint32_t blocks_per_page(const PageDirectoryHeader& h) {
  return std::max<std::uint32_t>(1, h.page_size[0] * h.page_size[1] * h.page_size[2] / kBlockCells);
}

DecodedLookup directory_of(const PackageReader& reader, const LookupPages& pages, std::uint32_t level) {
  DecodedLookup decoded;
  decoded.level = level;
  decoded.path = reader.path().string();
  decoded.header = pages.header();
  decoded.entries = pages.entries();
  return decoded;
}

}  // namespace

const char* to_string(LookupBackend backend) { return name_of(kBackendNames, backend); }
LookupBackend parse_lookup_backend(const std::string& text) {
  return parse_named(kBackendNames, text, "lookup back end");
}

LookupBackend resolved_backend(LookupBackend backend) {
  // The sparse back end has not run on a GPU yet (no GPU has been lent to this project's checks): `auto` picks the
  // paged one everywhere until scripts/gpu-bundle's check has passed it on one.
  return backend == LookupBackend::automatic ? LookupBackend::paged : backend;
}

DecodedPage decode_page(const PageDirectoryHeader& header, const PageEntry& entry,
                        std::span<const std::uint64_t> codes) {
  const std::uint32_t blocks = blocks_per_page(header);
  DecodedPage page;
  page.block_bits.assign((blocks + 31) / 32, 0u);
  const std::uint64_t first = entry.first_point;
  for (std::size_t k = 0; k < codes.size(); ++k) {
    const std::uint64_t block = codes[k] / kBlockCells, cell = codes[k] % kBlockCells;
    const std::uint32_t bit = 1u << (block % 32);
    std::uint32_t& word = page.block_bits[block / 32];
    if (!(word & bit)) {  // codes increase: a block's cells come together, its first cell first
      word |= bit;
      page.block_cells.push_back(0);
      page.block_first.push_back(static_cast<std::uint32_t>(first + k));
    }
    page.block_cells.back() |= std::uint64_t(1) << cell;
  }
  return page;
}

DecodedLookup decode_lookup(const PackageReader& reader, std::uint32_t level) {
  const LookupPages pages(reader, level);
  DecodedLookup decoded = directory_of(reader, pages, level);
  decoded.pages.reserve(decoded.entries.size());
  for (std::uint32_t e = 0; e < decoded.entries.size(); ++e)
    decoded.pages.push_back(decode_page(decoded.header, decoded.entries[e], pages.read_page_codes(decoded.entries[e])));
  return decoded;
}

DecodedLookup decode_lookup_directory(const PackageReader& reader, std::uint32_t level) {
  return directory_of(reader, LookupPages(reader, level), level);
}

std::uint64_t GpuLookupTable::base_gpu_bytes(const DecodedLookup& directory) {
  const auto& h = directory.header;
  std::uint64_t table = 4;
  for (int a = 0; a < 3; ++a) table *= std::max<std::uint32_t>(1, (h.grid_cells + h.page_size[a] - 1) / h.page_size[a]);
  return table + 8;  // the page table, and a spare word in each buffer of the pool
}

std::uint64_t GpuLookupTable::page_gpu_bytes(const DecodedLookup& directory, const DecodedPage& page) {
  const std::uint32_t block_words = (blocks_per_page(directory.header) + 31) / 32;
  return 4 * (1 + block_words) + 4 * kBlockWords * page.block_cells.size();
}

std::unique_ptr<GpuLookupTable> GpuLookupTable::without_pages(const DecodedLookup& directory, LookupBackend backend) {
  return std::unique_ptr<GpuLookupTable>(new GpuLookupTable(directory, backend, false));
}

GpuLookupTable::GpuLookupTable(const DecodedLookup& decoded, LookupBackend backend)
    : GpuLookupTable(decoded, backend, true) {}

GpuLookupTable::GpuLookupTable(const DecodedLookup& decoded, LookupBackend backend, bool upload_all)
    : backend_(resolved_backend(backend)), level_(decoded.level), path_(decoded.path) {
  if (backend_ == LookupBackend::sparse && !epoxy_has_gl_extension("GL_ARB_sparse_texture"))
    throw Error(ErrorKind::environment,
                "the sparse lookup back end: this OpenGL driver has no GL_ARB_sparse_texture (use the paged back end)");
  const auto& header = decoded.header;
  grid_cells_ = header.grid_cells;
  for (int a = 0; a < 3; ++a) {
    page_[a] = header.page_size[a];
    page_shift_[a] = static_cast<std::uint32_t>(std::countr_zero(page_[a]));
    pages_per_axis_[a] = std::max<std::uint32_t>(1, (grid_cells_ + page_[a] - 1) / page_[a]);
  }
  blocks_per_page_ = blocks_per_page(header);
  block_words_ = (blocks_per_page_ + 31) / 32;
  for (const PageEntry& entry : decoded.entries) pages_.push_back({entry.page[0], entry.page[1], entry.page[2]});
  slot_of_entry_.assign(pages_.size(), 0);

  const std::uint64_t table_words = std::uint64_t(pages_per_axis_[0]) * pages_per_axis_[1] * pages_per_axis_[2];
  if (table_words * 4 > static_cast<std::uint64_t>(gl_integer(GL_MAX_SHADER_STORAGE_BLOCK_SIZE)))
    throw Error(ErrorKind::environment, path_ + ": level " + std::to_string(level_) + " has " +
                                            std::to_string(table_words) +
                                            " pages, more than this driver's storage buffers index (bake the lookup "
                                            "with larger pages)");
  page_table_ = make_buffer(std::vector<std::uint32_t>(table_words, 0));
  check_gl("lookup page table");

  if (backend_ == LookupBackend::sparse) {
    // One RGBA32UI texel per block: its cells (2 words) and first point.
    const std::uint32_t block_texels = std::max<std::uint32_t>(grid_cells_ / 4, 1);
    GLint sizes = 0, px = 0, py = 0, pz = 0;
    glGetInternalformativ(GL_TEXTURE_3D, GL_RGBA32UI, GL_NUM_VIRTUAL_PAGE_SIZES_ARB, 1, &sizes);
    if (sizes > 0) {
      glGetInternalformativ(GL_TEXTURE_3D, GL_RGBA32UI, GL_VIRTUAL_PAGE_SIZE_X_ARB, 1, &px);
      glGetInternalformativ(GL_TEXTURE_3D, GL_RGBA32UI, GL_VIRTUAL_PAGE_SIZE_Y_ARB, 1, &py);
      glGetInternalformativ(GL_TEXTURE_3D, GL_RGBA32UI, GL_VIRTUAL_PAGE_SIZE_Z_ARB, 1, &pz);
    }
    if (sizes <= 0 || px <= 0 || py <= 0 || pz <= 0)
      throw Error(ErrorKind::environment,
                  "the sparse lookup back end: the driver reports no virtual page size for RGBA32UI 3D textures");
    driver_page_[0] = px, driver_page_[1] = py, driver_page_[2] = pz;
    const GLint max_sparse = gl_integer(GL_MAX_SPARSE_3D_TEXTURE_SIZE_ARB);
    if (block_texels > static_cast<std::uint32_t>(max_sparse))
      throw Error(ErrorKind::environment, "the sparse lookup back end: level " + std::to_string(level_) + " (" +
                                              std::to_string(block_texels) +
                                              "^3 blocks) is larger than the driver's sparse 3D limit " +
                                              std::to_string(max_sparse) + " (use the paged back end)");
    glCreateTextures(GL_TEXTURE_3D, 1, &blocks_);
    use_nearest(blocks_);
    // A level smaller than a driver page cannot be sparse (sizes must be page multiples): a small dense texture,
    // wholly committed, read by the same shader.
    const bool sparse = block_texels % px == 0 && block_texels % py == 0 && block_texels % pz == 0;
    if (sparse) {
      glTextureParameteri(blocks_, GL_TEXTURE_SPARSE_ARB, GL_TRUE);
      glTextureParameteri(blocks_, GL_VIRTUAL_PAGE_SIZE_INDEX_ARB, 0);
      const std::uint32_t page_texels[3] = {std::max(page_[0] / 4, 1u), std::max(page_[1] / 4, 1u),
                                            std::max(page_[2] / 4, 1u)};
      commits_ = std::make_unique<SparseCommitPlan>(
          SparseCommitPlan::Coordinate{block_texels, block_texels, block_texels},
          SparseCommitPlan::Coordinate{driver_page_[0], driver_page_[1], driver_page_[2]},
          SparseCommitPlan::Coordinate{page_texels[0], page_texels[1], page_texels[2]}, 16);
    }
    glTextureStorage3D(blocks_, 1, GL_RGBA32UI, block_texels, block_texels, block_texels);
    check_gl("glTextureStorage3D(sparse lookup blocks)");
    if (!sparse) {
      const std::uint32_t zero[4] = {0, 0, 0, 0};
      glClearTexImage(blocks_, 0, GL_RGBA_INTEGER, GL_UNSIGNED_INT, zero);
    }
  } else {
    write_paged_pool();
  }
  gpu_bytes_ = allocated_bytes();
  if (upload_all) {
    std::vector<std::uint32_t> all(pages_.size());
    for (std::size_t e = 0; e < all.size(); ++e) all[e] = static_cast<std::uint32_t>(e);
    update_pages({}, all, decoded.pages);
  }
}

GpuLookupTable::~GpuLookupTable() {
  glDeleteBuffers(1, &page_table_);
  glDeleteBuffers(1, &page_records_);
  if (backend_ == LookupBackend::sparse)
    glDeleteTextures(1, &blocks_);
  else
    glDeleteBuffers(1, &blocks_);
}

// The paged pool from the resident pages: a record per slot (first block, block bits) and their blocks one page
// after another, sized exactly (what base_gpu_bytes and page_gpu_bytes plan).
void GpuLookupTable::write_paged_pool() {
  std::vector<std::uint32_t> records, blocks;
  records.reserve(resident_.size() * (1 + block_words_));
  for (const DecodedPage& page : resident_) {
    records.push_back(static_cast<std::uint32_t>(blocks.size() / kBlockWords));
    for (std::uint32_t w = 0; w < block_words_; ++w)
      records.push_back(w < page.block_bits.size() ? page.block_bits[w] : 0);
    for (std::size_t b = 0; b < page.block_cells.size(); ++b)
      blocks.insert(blocks.end(), {static_cast<std::uint32_t>(page.block_cells[b]),
                                   static_cast<std::uint32_t>(page.block_cells[b] >> 32), page.block_first[b]});
  }
  glDeleteBuffers(1, &page_records_);
  glDeleteBuffers(1, &blocks_);
  // A spare word each, so that an empty pool is a valid buffer and the bytes are what base_gpu_bytes and
  // page_gpu_bytes plan.
  records.push_back(0);
  blocks.push_back(0);
  page_records_ = make_buffer(records);
  blocks_ = make_buffer(blocks);
  pool_bytes_ = (records.size() + blocks.size()) * 4;
  check_gl("lookup block pool");
}

// The block texels of a package page (sparse): its blocks' cells and first points, zero where empty (or the whole
// page zero when `page` is null).
void GpuLookupTable::write_sparse_page(std::uint32_t entry, const DecodedPage* page) {
  const std::uint32_t t[3] = {std::max(page_[0] / 4, 1u), std::max(page_[1] / 4, 1u), std::max(page_[2] / 4, 1u)};
  std::vector<std::uint32_t> texels(std::size_t(t[0]) * t[1] * t[2] * 4, 0u);
  if (page) {
    std::size_t next = 0;
    for (std::uint32_t b = 0; b < blocks_per_page_; ++b) {
      if (!(page->block_bits[b / 32] & (1u << (b % 32)))) continue;
      // Block b is the b-th Morton run of 64 cells: its texel inside the page is the Morton decode of b.
      std::uint32_t x = 0, y = 0, z = 0;
      for (int bit = 0; bit < 10; ++bit) {
        x |= ((b >> (3 * bit)) & 1u) << bit;
        y |= ((b >> (3 * bit + 1)) & 1u) << bit;
        z |= ((b >> (3 * bit + 2)) & 1u) << bit;
      }
      std::uint32_t* texel = &texels[((std::size_t(z) * t[1] + y) * t[0] + x) * 4];
      texel[0] = static_cast<std::uint32_t>(page->block_cells[next]);
      texel[1] = static_cast<std::uint32_t>(page->block_cells[next] >> 32);
      texel[2] = page->block_first[next];
      ++next;
    }
  }
  glTextureSubImage3D(blocks_, 0, pages_[entry][0] * t[0], pages_[entry][1] * t[1], pages_[entry][2] * t[2], t[0], t[1],
                      t[2], GL_RGBA_INTEGER, GL_UNSIGNED_INT, texels.data());
}

void GpuLookupTable::update_pages(std::span<const std::uint32_t> evict, std::span<const std::uint32_t> upload,
                                  std::span<const DecodedPage> pages) {
  if (pages.size() != upload.size())
    throw Error(ErrorKind::usage, path_ + ": level " + std::to_string(level_) + ": " + std::to_string(upload.size()) +
                                      " pages to upload with " + std::to_string(pages.size()) + " decoded");
  for (std::span<const std::uint32_t> list : {evict, upload})
    for (std::uint32_t e : list)
      if (e >= pages_.size())
        throw Error(ErrorKind::usage, path_ + ": level " + std::to_string(level_) + " has no page " +
                                          std::to_string(e) + " (it stores " + std::to_string(pages_.size()) + ")");
  const GLint dx = GLint(driver_page_[0]), dy = GLint(driver_page_[1]), dz = GLint(driver_page_[2]);
  // glTexPageCommitmentARB works on the texture bound to the active unit's target.
  if (commits_) glBindTexture(GL_TEXTURE_3D, blocks_);
  const auto commit = [&](const std::vector<SparseCommitPlan::Coordinate>& driver, bool on) {
    for (const auto& d : driver) {
      glTexPageCommitmentARB(GL_TEXTURE_3D, 0, GLint(d[0]) * dx, GLint(d[1]) * dy, GLint(d[2]) * dz, dx, dy, dz, on);
      // A driver page committed anew may hold other package pages' blocks, which must read as empty.
      if (on) {
        const std::uint32_t zero[4] = {0, 0, 0, 0};
        glClearTexSubImage(blocks_, 0, GLint(d[0]) * dx, GLint(d[1]) * dy, GLint(d[2]) * dz, dx, dy, dz,
                           GL_RGBA_INTEGER, GL_UNSIGNED_INT, zero);
      }
    }
  };
  std::vector<std::uint32_t> changed;  // entries whose page table word changes
  for (std::uint32_t e : evict) {
    const std::uint32_t slot = slot_of_entry_[e];
    if (slot == 0) continue;
    slot_of_entry_[e] = 0;
    entry_of_slot_[slot - 1] = kNoSlot;
    --pages_resident_;
    if (backend_ == LookupBackend::paged) {
      blocks_resident_ -= resident_[slot - 1].block_cells.size();
      resident_[slot - 1] = {};
    } else if (commits_) {
      commit(commits_->release(pages_[e]), false);
    } else {
      write_sparse_page(e, nullptr);
    }
    changed.push_back(e);
  }
  for (std::size_t i = 0; i < upload.size(); ++i) {
    const std::uint32_t e = upload[i];
    if (slot_of_entry_[e] != 0) continue;
    // The first free slot: slots of evicted pages are reused before the table grows.
    std::uint32_t slot = 0;
    while (slot < entry_of_slot_.size() && entry_of_slot_[slot] != kNoSlot) ++slot;
    if (slot == entry_of_slot_.size()) {
      entry_of_slot_.push_back(kNoSlot);
      resident_.emplace_back();
    }
    entry_of_slot_[slot] = e;
    slot_of_entry_[e] = slot + 1;
    ++pages_resident_;
    blocks_resident_ += pages[i].block_cells.size();
    if (backend_ == LookupBackend::paged) {
      resident_[slot] = pages[i];
    } else {
      if (commits_) commit(commits_->hold(pages_[e]), true);
      write_sparse_page(e, &pages[i]);
    }
    changed.push_back(e);
  }
  if (commits_) glBindTexture(GL_TEXTURE_3D, 0);
  // The slots stay one run: the last page moves into each hole left, so the pool holds exactly the resident pages.
  for (std::uint32_t hole = 0; hole < entry_of_slot_.size(); ++hole) {
    while (!entry_of_slot_.empty() && entry_of_slot_.back() == kNoSlot) {
      entry_of_slot_.pop_back();
      resident_.pop_back();
    }
    if (hole >= entry_of_slot_.size() || entry_of_slot_[hole] != kNoSlot) continue;
    const std::uint32_t moved = entry_of_slot_.back();
    entry_of_slot_[hole] = moved;
    resident_[hole] = std::move(resident_.back());
    entry_of_slot_.pop_back();
    resident_.pop_back();
    slot_of_entry_[moved] = hole + 1;
    changed.push_back(moved);
  }
  if (backend_ == LookupBackend::paged && !changed.empty()) write_paged_pool();
  // The page table: word by word for a few changes, whole (at level 11 with 16^3 pages, 8 MiB) for many.
  const std::size_t table_words = std::size_t(pages_per_axis_[0]) * pages_per_axis_[1] * pages_per_axis_[2];
  const auto word_of = [&](std::uint32_t e) {
    const auto& p = pages_[e];
    return (std::size_t(p[2]) * pages_per_axis_[1] + p[1]) * pages_per_axis_[0] + p[0];
  };
  if (changed.size() * 64 > table_words) {
    std::vector<std::uint32_t> table(table_words, 0);
    for (std::uint32_t e = 0; e < pages_.size(); ++e) table[word_of(e)] = slot_of_entry_[e];
    glNamedBufferSubData(page_table_, 0, GLsizeiptr(table_words * 4), table.data());
  } else {
    for (std::uint32_t e : changed) glNamedBufferSubData(page_table_, GLintptr(word_of(e) * 4), 4, &slot_of_entry_[e]);
  }
  check_gl("lookup page upload");
  gpu_bytes_ = allocated_bytes();
}

std::uint64_t GpuLookupTable::driver_pages_committed() const { return commits_ ? commits_->committed_pages() : 0; }

std::uint64_t GpuLookupTable::allocated_bytes() const {
  std::uint64_t bytes = std::uint64_t(pages_per_axis_[0]) * pages_per_axis_[1] * pages_per_axis_[2] * 4;
  if (backend_ == LookupBackend::paged) return bytes + pool_bytes_;
  if (commits_) return bytes + commits_->committed_bytes();
  const std::uint64_t texels = std::max<std::uint32_t>(grid_cells_ / 4, 1);
  return bytes + texels * texels * texels * 16;
}

std::vector<std::string> GpuLookupTable::shader_defines() const {
  if (backend_ == LookupBackend::sparse) return {"LOOKUP_SPARSE"};
  return {};
}

void GpuLookupTable::bind(const ShaderProgram& program) const {
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_LOOKUP_PAGE_TABLE, page_table_);
  if (backend_ == LookupBackend::sparse) {
    glBindTextureUnit(UNIT_LOOKUP_BLOCKS, blocks_);
  } else {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_LOOKUP_PAGE_RECORDS, page_records_);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_LOOKUP_BLOCKS, blocks_);
  }
  glUniform1i(program.uniform("lookup_grid_cells"), static_cast<GLint>(grid_cells_));
  glUniform3i(program.uniform("lookup_page_shift"), page_shift_[0], page_shift_[1], page_shift_[2]);
  glUniform3i(program.uniform("lookup_pages_per_axis"), pages_per_axis_[0], pages_per_axis_[1], pages_per_axis_[2]);
  glUniform1i(program.uniform("lookup_block_words"), static_cast<GLint>(block_words_));
  glUniform1i(program.uniform("lookup_octants"), page_[0] >= 8 && page_[1] >= 8 && page_[2] >= 8);
}

std::vector<std::uint32_t> GpuLookupTable::read_cells(std::span<const std::array<std::uint32_t, 3>> cells) const {
  std::vector<std::uint32_t> ids(cells.size(), 0);
  if (cells.empty()) return ids;
  const ShaderProgram probe({"lookup_probe.comp"}, shader_defines());
  probe.use();
  bind(probe);
  std::vector<std::uint32_t> in;
  for (const auto& c : cells) in.insert(in.end(), {c[0], c[1], c[2], 0u});
  GLuint buffers[2];
  glCreateBuffers(2, buffers);
  glNamedBufferStorage(buffers[0], GLsizeiptr(in.size() * 4), in.data(), 0);
  glNamedBufferStorage(buffers[1], GLsizeiptr(ids.size() * 4), nullptr, 0);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_PROBE_CELLS, buffers[0]);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_PROBE_IDS, buffers[1]);
  glUniform1ui(probe.uniform("probe_count"), static_cast<GLuint>(cells.size()));
  glDispatchCompute(static_cast<GLuint>((cells.size() + 63) / 64), 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  glGetNamedBufferSubData(buffers[1], 0, GLsizeiptr(ids.size() * 4), ids.data());
  glDeleteBuffers(2, buffers);
  check_gl("lookup probe");
  return ids;
}

std::uint32_t GpuLookupTable::read_cell(std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
  const std::array<std::uint32_t, 3> cell{x, y, z};
  return read_cells({&cell, 1}).front();
}

}  // namespace vxp
