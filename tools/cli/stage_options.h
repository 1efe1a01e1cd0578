// Options that several stage commands share (bake-lookup and convert).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "tools/svo/package_sections.h"

namespace vxp::cli {

// --page-size P or PXxPYxPZ (default 16) and --block-size B (default 4).
void add_page_size_options(CLI::App& sub, std::string& page_size, std::uint32_t& block_size);
// Throws vxp::Error (usage) for a page size that is not N or AxBxC.
LookupOptions lookup_options(const std::string& page_size, std::uint32_t block_size);

}  // namespace vxp::cli
