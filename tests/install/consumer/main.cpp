// Opens the package named on the command line with the installed headers and libraries and prints
// its section count: proof that an engine can build against `cmake --install` output.
#include <cstdio>

#include "vxp/formats/package_reader.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/version.h"

int main(int argc, char** argv) {
  if (argc != 2) return 1;
  const vxp::PackageReader reader(argv[1]);
  std::printf("vxp %s: %zu sections\n", VXP_VERSION_STRING, reader.sections().size());
  return 0;
}
