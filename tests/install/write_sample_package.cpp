// Writes the analytic-sphere sample package to argv[1] (for the install test's consumer).
#include <cstdio>

#include "test_support.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: write_sample_package OUT.vxp\n");
    return 1;
  }
  vxp::test::write_sphere_package(argv[1]);
  return 0;
}
