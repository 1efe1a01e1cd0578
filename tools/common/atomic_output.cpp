#include "atomic_output.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "vxp/formats/error.h"

namespace vxp {

void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path& temporary)>& write) {
  std::filesystem::path folder = target.parent_path();
  if (folder.empty()) folder = ".";
  if (::access(folder.c_str(), W_OK) != 0)
    throw_environment(target, std::string("cannot write in its folder: ") + std::strerror(errno));
  std::string name = target.stem().string();
  name.insert(name.begin(), '.');
  name += ".tmp-";
  name += std::to_string(::getpid());
  name += target.extension().string();
  const std::filesystem::path temporary = folder / name;
  try {
    write(temporary);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(temporary, target, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    throw_environment(target, "cannot move the output into place: " + ec.message());
  }
}

}  // namespace vxp
