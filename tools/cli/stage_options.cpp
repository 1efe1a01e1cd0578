#include "stage_options.h"

#include <cstdio>

#include "vxp/formats/error.h"

namespace vxp::cli {

void add_page_size_options(CLI::App& sub, std::string& page_size, std::uint32_t& block_size) {
  sub.add_option("--page-size", page_size,
                 "Lookup page: P for P^3 cells, or PXxPYxPZ (32x32x16 is the GPU sparse texture page of 32-bit texels)")
      ->capture_default_str();
  sub.add_option("--block-size", block_size, "Coarse occupancy block edge in cells (power of two)")
      ->capture_default_str();
}

void add_proxy_options(CLI::App& sub, ProxyOptions& proxy) {
  sub.add_option(
         "--proxy-level", proxy.proxy_level,
         "Finest level whose proxy is meshed from its own cells (at most 8); finer levels are tightened from it")
      ->capture_default_str()
      ->check(CLI::Range(1, 8));
  sub.add_option("--proxy-triangles", proxy.target_triangles,
                 "Decimation target of each meshed level, doubled per tightened level (0: no decimation, no limit)")
      ->capture_default_str();
  sub.add_option("--proxy-margin", proxy.margin, "Dilation in proxy-level cells before meshing")
      ->capture_default_str()
      ->check(CLI::Range(1, 4));
  sub.add_option(
         "--proxy-adaptivity", proxy.mesh_adaptivity,
         "Meshing adaptivity tried before uniform meshing (0: uniform only; higher: fewer triangles to decimate,"
         " more often refused for cutting into the voxels)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  sub.add_flag("--proxy-gap", proxy.measure_gap,
               "Measure each level's proxy gap (empty cells from the proxy to the voxels along rays of 26 views) into "
               "the stage's record");
}

LookupOptions lookup_options(const std::string& page_size, std::uint32_t block_size) {
  LookupOptions options;
  options.block_size = block_size;
  unsigned x = 0, y = 0, z = 0;
  char tail = 0;
  if (std::sscanf(page_size.c_str(), "%ux%ux%u%c", &x, &y, &z, &tail) == 3) {
    options.page_size = {x, y, z};
  } else if (std::sscanf(page_size.c_str(), "%u%c", &x, &tail) == 1) {
    options.page_size = {x, x, x};
  } else {
    throw Error(ErrorKind::usage, "--page-size takes N or AxBxC, not '" + page_size + "'");
  }
  return options;
}

}  // namespace vxp::cli
