// Writes an output file through a temporary file beside it, renamed into place only when the writer
// succeeded: a failed or killed tool never leaves a broken file under the target name.
#pragma once

#include <filesystem>
#include <functional>

namespace vxp {

// Calls `write(temporary_path)`; the temporary path keeps the target's extension (libraries such as
// OpenMesh pick the format from it). On success renames it over `target`; on any exception removes it
// and rethrows. Throws vxp::Error (environment) if the folder is not writable or the rename fails.
void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path& temporary)>& write);

}  // namespace vxp
