// Options that several stage commands share (bake-lookup, simplify-proxy and convert).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "tools/proxy/enclosing_proxy.h"
#include "tools/svo/package_sections.h"

namespace vxp::cli {

// --page-size P or PXxPYxPZ (default 16) and --block-size B (default 4).
void add_page_size_options(CLI::App& sub, std::string& page_size, std::uint32_t& block_size);
// --proxy-level, --proxy-triangles, --proxy-margin, --proxy-adaptivity, --proxy-gap.
void add_proxy_options(CLI::App& sub, ProxyOptions& proxy);
// Throws vxp::Error (usage) for a page size that is not N or AxBxC.
LookupOptions lookup_options(const std::string& page_size, std::uint32_t block_size);

}  // namespace vxp::cli
