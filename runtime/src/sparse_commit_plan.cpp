#include "sparse_commit_plan.h"

#include <algorithm>
#include <set>
#include <string>

#include "vxp/formats/error.h"

namespace vxp {

namespace {
std::string text(const SparseCommitPlan::Coordinate& c) {
  return std::to_string(c[0]) + "x" + std::to_string(c[1]) + "x" + std::to_string(c[2]);
}
}  // namespace

SparseCommitPlan::SparseCommitPlan(Coordinate texels, Coordinate driver_page, Coordinate package_page,
                                   std::uint32_t texel_bytes)
    : texels_(texels), driver_page_(driver_page), package_page_(package_page), texel_bytes_(texel_bytes) {
  for (int a = 0; a < 3; ++a)
    if (texels[a] == 0 || driver_page[a] == 0 || package_page[a] == 0 || texels[a] % driver_page[a] != 0)
      throw Error(ErrorKind::usage, "a sparse texture of " + text(texels) + " texels cannot hold driver pages of " +
                                        text(driver_page) + " and package pages of " + text(package_page));
  if (texel_bytes == 0) throw Error(ErrorKind::usage, "a sparse texture's texels take at least a byte");
}

std::uint64_t SparseCommitPlan::driver_page_bytes() const {
  return std::uint64_t(driver_page_[0]) * driver_page_[1] * driver_page_[2] * texel_bytes_;
}

std::vector<SparseCommitPlan::Coordinate> SparseCommitPlan::driver_pages_of(Coordinate page) const {
  Coordinate lo, hi;
  for (int a = 0; a < 3; ++a) {
    const std::uint64_t first = std::uint64_t(page[a]) * package_page_[a];
    const std::uint64_t last = std::min<std::uint64_t>(first + package_page_[a], texels_[a]) - 1;
    if (first >= texels_[a]) return {};  // outside the texture
    lo[a] = static_cast<std::uint32_t>(first / driver_page_[a]);
    hi[a] = static_cast<std::uint32_t>(last / driver_page_[a]);
  }
  std::vector<Coordinate> pages;
  for (std::uint32_t z = lo[2]; z <= hi[2]; ++z)
    for (std::uint32_t y = lo[1]; y <= hi[1]; ++y)
      for (std::uint32_t x = lo[0]; x <= hi[0]; ++x) pages.push_back({x, y, z});
  return pages;
}

std::vector<SparseCommitPlan::Coordinate> SparseCommitPlan::hold(Coordinate page) {
  ++held_[page];
  std::vector<Coordinate> commit;
  for (const Coordinate& d : driver_pages_of(page))
    if (refs_[d]++ == 0) commit.push_back(d);
  return commit;
}

std::vector<SparseCommitPlan::Coordinate> SparseCommitPlan::release(Coordinate page) {
  auto held = held_.find(page);
  if (held == held_.end())
    throw Error(ErrorKind::usage, "sparse commit plan: package page " + text(page) + " is not held");
  if (--held->second == 0) held_.erase(held);
  std::vector<Coordinate> decommit;
  for (const Coordinate& d : driver_pages_of(page)) {
    auto it = refs_.find(d);
    if (--it->second == 0) {
      refs_.erase(it);
      decommit.push_back(d);
    }
  }
  return decommit;
}

std::uint64_t SparseCommitPlan::bytes_for(const std::vector<Coordinate>& pages) const {
  std::set<Coordinate> driver;
  for (const Coordinate& p : pages)
    for (const Coordinate& d : driver_pages_of(p)) driver.insert(d);
  return driver.size() * driver_page_bytes();
}

}  // namespace vxp
