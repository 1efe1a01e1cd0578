// Which driver pages of a sparse 3D texture (GL_ARB_sparse_texture) a lookup table must commit, as plain code:
// the sparse back end of GpuLookupTable keeps one texel per block of 4^3 cells, so a package page of P cells per
// axis covers P/4 texels per axis, and a driver page (the size the driver reports, e.g. 16x16x16 texels of 16
// bytes: 64 KiB) holds one or several package pages, or part of one. A driver page is committed while any package
// page in it is held and decommitted when the last one goes: reference counts. The GL calls are a thin layer over
// the changes this returns (gpu_lookup_table.cpp), so the planning is unit-tested without a GPU.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <vector>

namespace vxp {

class SparseCommitPlan {
 public:
  using Coordinate = std::array<std::uint32_t, 3>;

  // A texture of `texels` per axis, driver pages of `driver_page` texels per axis of `texel_bytes` each, package
  // pages of `package_page` texels per axis. Throws vxp::Error (usage) unless every size is positive and `texels`
  // a multiple of `driver_page` on every axis (only such textures can be sparse).
  SparseCommitPlan(Coordinate texels, Coordinate driver_page, Coordinate package_page, std::uint32_t texel_bytes);

  // The driver pages package page `page` (its coordinate in package pages) lies in.
  std::vector<Coordinate> driver_pages_of(Coordinate page) const;
  // Holds a package page; returns the driver pages to commit (those no held page was in). Holding a page twice
  // counts twice.
  std::vector<Coordinate> hold(Coordinate page);
  // Releases a held package page; returns the driver pages to decommit (no held page left in them). Throws
  // vxp::Error (usage) for a page that is not held.
  std::vector<Coordinate> release(Coordinate page);

  std::uint64_t committed_pages() const { return refs_.size(); }
  std::uint64_t committed_bytes() const { return committed_pages() * driver_page_bytes(); }
  std::uint64_t driver_page_bytes() const;
  // What holding exactly `pages` would commit, in bytes (a budget plans with it before anything is held).
  std::uint64_t bytes_for(const std::vector<Coordinate>& pages) const;

 private:
  Coordinate texels_, driver_page_, package_page_;
  std::uint32_t texel_bytes_;
  std::map<Coordinate, std::uint32_t> refs_;  // held package pages per committed driver page
  std::map<Coordinate, std::uint32_t> held_;  // times each package page is held
};

}  // namespace vxp
