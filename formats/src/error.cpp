#include "vxp/formats/error.h"

namespace vxp {

namespace {
std::string join(const std::filesystem::path& file, std::string_view where, std::string_view what) {
  // Built with one reserve and plain appends: GCC 12's -Wrestrict misfires on chained append() (PR105329).
  std::string message;
  message.reserve(file.native().size() + where.size() + what.size() + 4);
  message += file.native();
  if (!where.empty()) {
    message += ": ";
    message += where;
  }
  message += ": ";
  message += what;
  return message;
}
}  // namespace

void throw_bad_input(const std::filesystem::path& file, std::string_view where, std::string_view what) {
  throw Error(ErrorKind::bad_input, join(file, where, what));
}

void throw_environment(const std::filesystem::path& file, std::string_view what) {
  throw Error(ErrorKind::environment, join(file, {}, what));
}

}  // namespace vxp
