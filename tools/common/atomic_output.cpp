#include "atomic_output.h"

#include <fcntl.h>
#include <stdlib.h>
#include <sys/stat.h>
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
  // A fresh, unpredictable name (mkstemps, O_EXCL) that keeps the extension the writer looks at.
  const std::string extension = target.extension().string();
  std::string file = target.stem().string();
  file.insert(file.begin(), '.');  // built in steps: GCC 12 -Wrestrict misfires on "." + string (PR105329)
  file += ".tmp-XXXXXX";
  file += extension;
  std::string name = (folder / file).string();
  const int fd = ::mkstemps(name.data(), static_cast<int>(extension.size()));
  if (fd < 0)
    throw_environment(target, std::string("cannot create a temporary file in its folder: ") + std::strerror(errno));
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  ::close(fd);
  const std::filesystem::path temporary = name;
  auto discard = [&] {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
  };
  try {
    write(temporary);
    // Flush before the rename, so that a crash cannot leave a renamed but empty file.
    const int sync_fd = ::open(temporary.c_str(), O_RDONLY | O_CLOEXEC);
    if (sync_fd < 0 || ::fsync(sync_fd) != 0) {
      const int err = errno;
      if (sync_fd >= 0) ::close(sync_fd);
      throw_environment(target, std::string("cannot flush the output to disk: ") + std::strerror(err));
    }
    ::close(sync_fd);
  } catch (...) {
    discard();
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(temporary, target, ec);
  if (ec) {
    discard();
    throw_environment(target, "cannot move the output into place: " + ec.message());
  }
}

}  // namespace vxp
