// Writes the package seed corpus of fuzz_package into the folder given: the tests' sample sphere package with
// each codec, page size and level range (small levels: the fuzzer mutates small inputs fastest).
#include <cstdio>

#include "test_support.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s FOLDER\n", argv[0]);
    return 1;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  using vxp::pkg::Codec;
  int n = 0;
  for (Codec codec : {Codec::none, Codec::zstd})
    for (std::uint32_t page : {2u, 4u})
      for (std::uint32_t finest : {2u, 3u}) {
        vxp::test::SamplePackageOptions options{finest, 1, page, codec};
        const auto path = dir / ("sphere-" + std::string(codec == Codec::none ? "none" : "zstd") + "-p" +
                                 std::to_string(page) + "-L" + std::to_string(finest) + ".vxp");
        vxp::test::write_sphere_package(path, options);
        ++n;
      }
  std::printf("%d packages in %s\n", n, dir.c_str());
  return 0;
}
