// Malformed and hostile inputs (issue 8): every one a clear vxp::Error naming the file (or a counted skip), never a
// crash; and outputs that cannot be written (read-only folder, full disk) leave no partial file and lose nothing.
#include <gtest/gtest.h>

#include <sys/mount.h>
#include <unistd.h>
#include <zstd.h>

#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <random>

#include "test_support.h"
#include "tests/fuzz/draco_glb.h"
#include "tests/voxelize/analytic_meshes.h"
#include "tools/inspect/inspect.h"
#include "tools/mesh_import/mesh_import.h"
#include "tools/svo/package_stages.h"
#include "tools/voxelize/voxelize.h"
#include "vxp/formats/codec.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"

namespace vxp::test {
namespace {

namespace fs = std::filesystem;
const fs::path kAssimp = "/usr/share/assimp/models";

#define SKIP_WITHOUT(path) \
  if (!fs::exists(path)) GTEST_SKIP() << (path) << " is absent (Debian package assimp-testmodels)"

// The message of the vxp::Error that `body` throws; a failure if it throws nothing or something else.
template <typename Body>
std::string error_of(Body&& body, ErrorKind expected = ErrorKind::bad_input) {
  try {
    body();
  } catch (const Error& e) {
    EXPECT_EQ(static_cast<int>(e.kind()), static_cast<int>(expected)) << e.what();
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a vxp::Error: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return {};
}

// Files in `dir` (temporaries included: a failed write must leave none).
std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// ---------------------------------------------------------------------------------------------------------------
// Meshes

TEST(HostileFiles, EveryAssimpGltfIsImportedOrRefusedNamingTheFile) {
  SKIP_WITHOUT(kAssimp / "glTF2");
  std::map<std::string, int> outcomes;
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(kAssimp / "glTF2")) {
    const auto ext = e.path().extension().string();
    if (ext == ".gltf" || ext == ".glb") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_GT(files.size(), 20u);
  for (const auto& path : files) {
    SCOPED_TRACE(path.string());
    std::string outcome;
    try {
      const TriangleSoup soup = import_mesh(path);
      VoxelizeOptions options;
      options.level = 4;
      VoxelizeStats stats;
      voxelize(soup, options, path.string(), &stats);
      outcome =
          stats.skipped_non_finite || stats.skipped_degenerate ? "imported, triangles skipped and counted" : "imported";
      if (stats.skipped_non_finite)
        std::cout << "  " << path.lexically_relative(kAssimp).string() << ": " << stats.skipped_non_finite
                  << " triangles with a non-finite corner skipped\n";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::bad_input) << e.what();
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << "does not name the file: " << e.what();
      outcome = "refused";
      std::cout << "  " << path.lexically_relative(kAssimp).string() << ": " << e.what() << "\n";
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not a vxp::Error: " << e.what();
      outcome = "other exception";
    }
    ++outcomes[outcome];
  }
  for (const auto& [outcome, n] : outcomes) std::cout << "assimp glTF2: " << n << " " << outcome << "\n";
  EXPECT_EQ(outcomes.count("other exception"), 0u);
}

TEST(HostileFiles, TheMalformedAssimpGltfFilesAreEachAClearErrorOrACountedSkip) {
  const fs::path dir = kAssimp / "glTF2";
  SKIP_WITHOUT(dir / "IndexOutOfRange");
  // Refused: the message names the file and the element.
  const std::pair<const char*, const char*> refused[] = {
      {"IndexOutOfRange/IndexOutOfRange.gltf", "out of range"},
      {"IndexOutOfRange/AllIndicesOutOfRange.gltf", "out of range"},
      {"MissingBin/BoxTextured.gltf", "BoxTextured.gltf"},
      {"RecursiveNodes/RecursiveNodes.gltf", "node"},
      {"SchemaFailures/sceneWrongType.gltf", "sceneWrongType.gltf"},
      {"wrongTypes/badArray.gltf", "badArray.gltf"},
  };
  for (const auto& [file, says] : refused) {
    const std::filesystem::path path = dir / file;  // a lambda cannot capture a structured binding (C++17, clang 14)
    const std::string message = error_of([&] { import_mesh(path); });
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_NE(message.find(says), std::string::npos) << message;
  }
  // Infinite positions: imported, and the voxelizer skips and counts the triangles that have them.
  const auto infinite = dir / "BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb";
  VoxelizeStats stats;
  VoxelizeOptions options;
  options.level = 4;
  try {
    voxelize(import_mesh(infinite), options, infinite.string(), &stats);
    EXPECT_GT(stats.skipped_non_finite, 0u);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(infinite.string()), std::string::npos) << e.what();
  }
}

TEST(HostileFiles, AssimpInvalidMeshesAreRefusedNotACrash) {
  SKIP_WITHOUT(kAssimp / "invalid");
  for (const char* name : {"OutOfMemory.off", "empty.obj", "empty.off", "empty.ply", "malformed.obj"}) {
    const fs::path path = kAssimp / "invalid" / name;
    SCOPED_TRACE(path.string());
    const std::string message = error_of([&] { import_mesh(path); });
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  }
  // malformed2.obj is a cube whose object is named "-1" and some of whose faces OpenMesh drops: it imports.
  EXPECT_GT(import_mesh(kAssimp / "invalid/malformed2.obj").triangle_count(), 0u);
}

// Found in hardening: "OFF\n353535235358 6 0" made OpenMesh reserve gigabytes (bad_alloc). Now the reservation is
// capped by the file size and the lie is a parse error.
TEST(HostileFiles, AnOffHeaderClaimingBillionsOfVerticesIsABadInputNotAnAllocation) {
  const auto path = scratch_dir() / "huge.off";
  std::ofstream(path) << "OFF\n4000000000 4000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const std::string message = error_of([&] { import_mesh(path); });
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
}

// Found by fuzz_mesh_openmesh (the input is tests/fuzz/regressions/openmesh/off-face-corner-count-4294967293): the
// third face's corner count "-3.1-e2" reads as 4294967293 (an unsigned "-3"), and OpenMesh's OFF reader pushed that
// many corner indices before the importer saw the face: std::bad_alloc. Each count is now checked against the bytes
// after it (2 a corner in ASCII) before OpenMesh reads the file.
TEST(HostileFiles, AnOffFaceWhoseCornerCountOutrunsTheFileIsABadInputNamingTheFace) {
  const auto path = scratch_dir() / "corners.off";
  std::ofstream(path, std::ios::binary) << "OFF\n8 6 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n"
                                           "4 0 2 3 1\n4 4 5 7 61 -3.1-e2\n\nv 1e6 7 3\n4 0 4 6 ]\n4!1 3 7 5\n";
  std::string message = error_of([&] { import_mesh(path); });
  EXPECT_NE(message.find(path.string() + ": face 2: the corner count '-3.1-e2' reads as 4294967293 corners"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("the 37 bytes after it hold at most 18 (2 bytes a corner)"), std::string::npos) << message;

  // 2^32 - 1 corners written as such, and one more than the file could hold.
  std::ofstream(path, std::ios::binary) << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4294967295 0 1 2\n";
  message = error_of([&] { import_mesh(path); });
  EXPECT_NE(message.find(path.string() + ": face 0: the corner count '4294967295' reads as 4294967295 corners"),
            std::string::npos)
      << message;
  std::ofstream(path, std::ios::binary) << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2";
  message = error_of([&] { import_mesh(path); });
  EXPECT_NE(message.find(": face 0: the corner count '4' reads as 4 corners; the 6 bytes after it hold at most 3"),
            std::string::npos)
      << message;
}

// Four bytes of a binary OFF file: an unsigned integer or a float, little-endian.
std::string le32(std::uint32_t v) {
  std::string out;
  for (int i = 0; i < 4; ++i) out += static_cast<char>((v >> (8 * i)) & 0xff);
  return out;
}
std::string le32(float f) {
  std::uint32_t v;
  std::memcpy(&v, &f, 4);
  return le32(v);
}

// The same check in binary OFF (4 bytes a corner). OpenMesh reads binary OFF little-endian, whatever the OFF spec
// says; the header check this branch first had read big-endian and refused every binary OFF OpenMesh can read.
TEST(HostileFiles, ABinaryOffFaceWhoseCornerCountOutrunsTheFileIsABadInput) {
  const auto path = scratch_dir() / "corners.off";
  const std::string head = "OFF BINARY\n" + le32(3u) + le32(1u) + le32(0u);
  std::string vertices;
  for (float c : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) vertices += le32(c);
  std::ofstream(path, std::ios::binary) << head + vertices + le32(3u) + le32(0u) + le32(1u) + le32(2u);
  EXPECT_EQ(import_mesh(path).triangle_count(), 1u);

  std::ofstream(path, std::ios::binary) << head + vertices + le32(0xffffffffu) + le32(0u) + le32(1u) + le32(2u);
  const std::string message = error_of([&] { import_mesh(path); });
  EXPECT_NE(message.find(path.string() + ": face 0: the corner count 4294967295 reads as 4294967295 corners; the 12 "
                                         "bytes after it hold at most 3 (4 bytes a corner)"),
            std::string::npos)
      << message;
}

// The walk that checks the counts reads what OpenMesh reads: vertex normals (NOFF), colours on vertex and face lines
// (COFF), texture coordinates (STOFF) import as before.
TEST(HostileFiles, OffFilesWithNormalsColoursAndTextureCoordinatesStillImport) {
  const auto path = scratch_dir() / "flavours.off";
  const std::pair<const char*, const char*> cases[] = {
      {"NOFF", "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n"},
      {"COFF", "COFF\n3 1 0\n0 0 0 255 0 0\n1 0 0 0 255 0\n0 1 0 0 0 255\n3 0 1 2 10 20 30\n"},
      {"STOFF", "STOFF\n3 1 0\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n"},
      {"a quad, no final newline", "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3"},
  };
  for (const auto& [name, text] : cases) {
    SCOPED_TRACE(name);
    std::ofstream(path, std::ios::binary) << text;
    EXPECT_GT(import_mesh(path).triangle_count(), 0u);
  }
}

// An OFF file that ends before the faces its header counts, or whose face holds something other than a vertex
// index, was read on by OpenMesh with whatever its stream last held (degenerate faces, quietly). Now bad input.
TEST(HostileFiles, AnOffFileThatEndsEarlyOrHoldsAStrayTokenIsABadInputNamingTheElement) {
  const auto path = scratch_dir() / "short.off";
  std::ofstream(path, std::ios::binary) << "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_NE(error_of([&] {
              import_mesh(path);
            }).find(path.string() + ": face 1: expected its corner count, found the end of the file"),
            std::string::npos);
  std::ofstream(path, std::ios::binary) << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 x 2\n";
  EXPECT_NE(error_of([&] {
              import_mesh(path);
            }).find(path.string() + ": face 0: corner 1 of 3: expected a vertex index, found 'x'"),
            std::string::npos);
  std::ofstream(path, std::ios::binary) << "OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n";
  EXPECT_NE(error_of([&] { import_mesh(path); }).find(path.string() + ": vertex 1: expected 3 coordinates"),
            std::string::npos);
}

// A fuzz regression input imports as a mesh or fails with a vxp::Error that names the file; anything else fails.
void expect_mesh_or_error_naming(const fs::path& path) {
  try {
    (void)import_mesh(path);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a vxp::Error: " << e.what();
  }
}

// Every input a fuzz target crashed on (tests/fuzz/regressions/openmesh; the first byte picks the format as in
// fuzz_mesh_openmesh) imports or is a vxp::Error naming the file.
TEST(HostileFiles, EveryOpenMeshFuzzRegressionInputIsAMeshOrAVxpError) {
  static const char* const kNames[] = {"input.obj", "input.off", "input.stl", "input.ply"};
  const fs::path dir = fs::path(VXP_SOURCE_DIR) / "tests/fuzz/regressions/openmesh";
  int inputs = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    SCOPED_TRACE(entry.path().string());
    const std::vector<std::byte> bytes = read_file(entry.path());
    ASSERT_FALSE(bytes.empty());
    const fs::path path = scratch_dir() / kNames[static_cast<unsigned char>(bytes[0]) % 4];
    write_file(path, std::vector<std::byte>(bytes.begin() + 1, bytes.end()));
    expect_mesh_or_error_naming(path);
    ++inputs;
  }
  EXPECT_GT(inputs, 0);
}

// The same for tests/fuzz/regressions/gltf and draco, read as fuzz_mesh_gltf reads its inputs: "glTF" starts a GLB,
// "DRACO" a bare Draco stream (wrapped into a GLB, tests/fuzz/draco_glb.h, as fuzz_mesh_draco wraps all of its
// inputs), anything else is glTF JSON.
TEST(HostileFiles, EveryGltfAndDracoFuzzRegressionInputIsAMeshOrAVxpError) {
  int inputs = 0;
  std::vector<fs::path> files;
  for (const char* target : {"gltf", "draco"})
    for (const auto& entry : fs::directory_iterator(fs::path(VXP_SOURCE_DIR) / "tests/fuzz/regressions" / target))
      files.push_back(entry.path());
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    std::vector<std::byte> bytes = read_file(file);
    const std::string head(reinterpret_cast<const char*>(bytes.data()), std::min<std::size_t>(bytes.size(), 5));
    fs::path path = scratch_dir() / "input.gltf";
    if (head == "DRACO") {
      const auto glb = fuzz::draco_glb(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      bytes.assign(reinterpret_cast<const std::byte*>(glb.data()),
                   reinterpret_cast<const std::byte*>(glb.data()) + glb.size());
      path = scratch_dir() / "input.glb";
    } else if (head.rfind("glTF", 0) == 0) {
      path = scratch_dir() / "input.glb";
    }
    write_file(path, bytes);
    expect_mesh_or_error_naming(path);
    ++inputs;
  }
  EXPECT_GT(inputs, 0);
}

// The error of importing the glTF regression input `regression` (tests/fuzz/regressions/gltf) written as `name`;
// it must name the file.
std::string gltf_regression_error(const std::string& name, const std::string& regression) {
  const fs::path path = scratch_dir() / name;
  write_file(path, read_file(fs::path(VXP_SOURCE_DIR) / "tests/fuzz/regressions/gltf" / regression));
  const std::string message = error_of([&] { import_mesh(path); });
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  return message;
}

// The bufferView of a GLB's image ran past its buffer, and Debian's tinygltf handed its bytes over unchecked (an
// out-of-bounds read; found by fuzz_mesh_gltf): refused, naming the image and the view.
TEST(HostileFiles, AGlbImageWhoseBufferViewPassesItsBufferIsRefusedNamingTheView) {
  const std::string message = gltf_regression_error("image.glb", "glb-image-view-past-its-buffer");
  EXPECT_NE(message.find("reaches past the end of its buffer"), std::string::npos) << message;
}

// A GLB whose index accessor holds floats (componentType 5126): each index was a float cast to uint32, undefined
// behaviour for 7.2e22 (found by fuzz_mesh_gltf): refused, naming the primitive and the component type.
TEST(HostileFiles, AGltfIndexAccessorOfFloatsIsRefusedNamingItsComponentType) {
  const std::string message = gltf_regression_error("float-indices.glb", "indices-float-accessor");
  EXPECT_NE(message.find("mesh 0 primitive 0"), std::string::npos) << message;
  EXPECT_NE(message.find("indices are of component type 5126"), std::string::npos) << message;
}

// A Draco stream of 279 bytes whose header claims 197,668,439 faces made Draco allocate 2.4 GB before reading them
// (found by fuzz_mesh_draco): refused before Draco reads it, naming the counts.
TEST(HostileFiles, ADracoStreamClaimingMoreFacesThanItsBytesCanHoldIsRefusedBeforeDecoding) {
  const auto stream = read_file(fs::path(VXP_SOURCE_DIR) / "tests/fuzz/regressions/draco/edgebreaker-face-count-oom");
  const auto glb = fuzz::draco_glb(reinterpret_cast<const std::uint8_t*>(stream.data()), stream.size());
  const fs::path path = scratch_dir() / "draco.glb";
  write_file(path, std::vector<std::byte>(reinterpret_cast<const std::byte*>(glb.data()),
                                          reinterpret_cast<const std::byte*>(glb.data()) + glb.size()));
  const std::string message = error_of([&] { import_mesh(path); });
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  EXPECT_NE(message.find("197668439 faces in 279 bytes"), std::string::npos) << message;
  // Version 1.1, 32-bit counts: 92 bytes claiming 16,843,009 faces kept Draco busy for 11 s.
  const auto old =
      read_file(fs::path(VXP_SOURCE_DIR) / "tests/fuzz/regressions/draco/edgebreaker-v1.1-face-count-slow");
  const auto old_glb = fuzz::draco_glb(reinterpret_cast<const std::uint8_t*>(old.data()), old.size());
  write_file(path, std::vector<std::byte>(reinterpret_cast<const std::byte*>(old_glb.data()),
                                          reinterpret_cast<const std::byte*>(old_glb.data()) + old_glb.size()));
  const std::string old_message = error_of([&] { import_mesh(path); });
  EXPECT_NE(old_message.find("16843009 faces in 92 bytes"), std::string::npos) << old_message;
}

TEST(HostileFiles, APlyHeaderClaimingBillionsOfElementsIsABadInput) {
  const auto path = scratch_dir() / "huge.ply";
  std::ofstream(path) << "ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
                         "property float z\nelement face 4000000000\nproperty list uchar int vertex_indices\n"
                         "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  error_of([&] { import_mesh(path); });
}

// Found by fuzz_mesh_openmesh: OpenMesh's PLY reader looped forever on a header without end_header.
TEST(HostileFiles, APlyHeaderWithoutEndHeaderIsABadInputNotAHang) {
  const auto path = scratch_dir() / "open.ply";
  std::ofstream(path) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                         "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                         "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  // The first data line is where the header check stops: not a header line.
  EXPECT_NE(error_of([&] { import_mesh(path); }).find(path.string() + ": header: line 9"), std::string::npos);
  // A garbled format line (found by fuzz_mesh_openmesh, also a hang).
  std::ofstream(path) << "ply\nformat binary_little_endian \xd5\xd1"
                         "ent VCGLIB generated\nelement vertex 8\n"
                         "property float x\nproperty float y\nproperty float z\nend_header\n";
  EXPECT_NE(error_of([&] { import_mesh(path); }).find("line 2"), std::string::npos);
  // A version >> cannot read as a float (found by fuzz_mesh_openmesh, a hang in OpenMesh's header loop).
  std::ofstream(path) << "ply\nformat binary_little_endian \xe1"
                         "1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  EXPECT_NE(error_of([&] { import_mesh(path); }).find(path.string() + ": header: line 2: not a PLY header line"),
            std::string::npos);
  // A property before any element (found by fuzz_mesh_openmesh: a SEGV in OpenMesh's header parser).
  std::ofstream(path) << "ply\nformat ascii 1.0\nproperty float x\nelement vertex 1\nend_header\n0\n";
  EXPECT_NE(error_of([&] { import_mesh(path); }).find("a property before any element"), std::string::npos);
}

// A triangle as a PLY file: the header's format line, then vertices and one face in that format (binary values in
// its byte order); `face_count` is the face's corner count as written (ASCII) or as the list's count type holds it.
std::string ply_triangle(const std::string& format, const std::string& count_type, const std::string& face_count,
                         std::uint32_t binary_count = 3) {
  std::string out = "ply\nformat " + format +
                    " 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\n"
                    "property list " +
                    count_type + " int vertex_indices\nend_header\n";
  if (format == "ascii") return out + "0 0 0\n1 0 0\n0 1 0\n" + face_count + " 0 1 2\n";
  const bool big = format == "binary_big_endian";
  auto put = [&](std::uint32_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out += static_cast<char>((v >> (8 * (big ? bytes - 1 - i : i))) & 0xff);
  };
  for (float c : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) {
    std::uint32_t v;
    std::memcpy(&v, &c, 4);
    put(v, 4);
  }
  put(binary_count, count_type == "uchar" ? 1 : 4);
  for (std::uint32_t i : {0u, 1u, 2u}) put(i, 4);
  return out;
}

// Found by fuzz_mesh_openmesh (tests/fuzz/regressions/openmesh/ply-ascii-face-list-oom): an ASCII PLY whose last
// vertex line was cut short, so the face's corner count OpenMesh read was "-1.000000": 4294967295 corners, pushed
// one by one before the importer saw the face (2 GiB, then std::bad_alloc). The body is now walked first, every
// value where OpenMesh reads it: a count must be a count and fit in the bytes after it, in ASCII and in binary.
TEST(HostileFiles, APlyFaceWhoseCornerCountIsNotACountOrOutrunsTheFileIsABadInputNamingTheFace) {
  const auto path = scratch_dir() / "corners.ply";
  for (const char* format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
    SCOPED_TRACE(format);
    std::ofstream(path, std::ios::binary) << ply_triangle(format, "uchar", "3");
    EXPECT_EQ(import_mesh(path).triangle_count(), 1u);
    std::ofstream(path, std::ios::binary) << ply_triangle(format, "int", "3");
    EXPECT_EQ(import_mesh(path).triangle_count(), 1u);
  }
  std::ofstream(path, std::ios::binary) << ply_triangle("ascii", "uchar", "-1.000000");
  EXPECT_NE(error_of([&] {
              import_mesh(path);
            }).find(path.string() + ": face 0: expected its corner count, found '-1.000000'"),
            std::string::npos);
  std::ofstream(path, std::ios::binary) << ply_triangle("ascii", "uchar", "4294967295");
  EXPECT_NE(error_of([&] { import_mesh(path); })
                .find(": face 0: the corner count '4294967295' reads as 4294967295 corners; the 7 bytes after it hold "
                      "at most 3 (2 bytes a corner)"),
            std::string::npos);
  std::ofstream(path, std::ios::binary) << ply_triangle("ascii", "uchar", "4");
  EXPECT_NE(error_of([&] {
              import_mesh(path);
            }).find(": face 0: the corner count '4' reads as 4 corners; the 7 bytes after it hold at most 3"),
            std::string::npos);
  std::ofstream(path, std::ios::binary) << ply_triangle("binary_little_endian", "int", "", 0xffffffffu);
  EXPECT_NE(error_of([&] { import_mesh(path); })
                .find(path.string() + ": face 0: the corner count reads as 4294967295 corners; the 12 bytes after "
                                      "it hold at most 3 (4 bytes a corner)"),
            std::string::npos);
  // -2 as a big-endian int: readInteger makes it 4294967294 corners.
  std::ofstream(path, std::ios::binary) << ply_triangle("binary_big_endian", "int", "", 0xfffffffeu);
  EXPECT_NE(error_of([&] { import_mesh(path); }).find(": face 0: the corner count reads as 4294967294 corners"),
            std::string::npos);
}

// The rest of what OpenMesh's PLY reader would read other than the file means it: a value that is not a number of
// its property's kind (the stream fails there and every value after it is stale), a file that ends before its
// elements, a list other than a face's vertex_indices (OpenMesh skips it as one value), and OpenMesh 9's binary
// quirk: after a comment line just before end_header it starts reading one byte into the data (no triangles).
TEST(HostileFiles, APlyBodyOpenMeshWouldMisreadIsABadInputNamingTheElement) {
  const auto path = scratch_dir() / "misread.ply";
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\n";
  const std::pair<std::string, std::string> cases[] = {
      {head + "end_header\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n",
       ": vertex 1: expected property 'y' (float), a number a float holds, found 'zero'"},
      {head + "end_header\n0 0 0\n1 1e39 0\n0 1 0\n3 0 1 2\n", ": vertex 1: expected property 'y' (float)"},
      {head + "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n",
       ": face 0: corner 1 of 3: expected a vertex index, found '-1'"},
      {head + "end_header\n0 0 0\n1 0 0\n", ": vertex 2: expected property 'x' (float), found the end of the file"},
      {head + "property uchar red\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 0.5\n",
       ": face 0: expected property 'red' (uchar), an integer, found '0.5'"},
      {head + "property list uchar float texcoord\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 2 0 0\n",
       ": header: line 9: a list property 'texcoord' in element face: only a face's vertex_indices can be a list"},
  };
  for (const auto& [text, expected] : cases) {
    SCOPED_TRACE(expected);
    std::ofstream(path, std::ios::binary) << text;
    EXPECT_NE(error_of([&] { import_mesh(path); }).find(path.string() + expected), std::string::npos);
  }
  std::string binary = ply_triangle("binary_little_endian", "uchar", "");
  binary.insert(binary.find("end_header"), "comment last\n");
  std::ofstream(path, std::ios::binary) << binary;
  EXPECT_NE(error_of([&] { import_mesh(path); }).find(": header: line 10: a comment just before end_header"),
            std::string::npos);
  // A comment elsewhere is fine, in ASCII even there.
  binary = ply_triangle("binary_little_endian", "uchar", "");
  binary.insert(binary.find("element vertex"), "comment first\n");
  std::ofstream(path, std::ios::binary) << binary;
  EXPECT_EQ(import_mesh(path).triangle_count(), 1u);
  std::ofstream(path, std::ios::binary) << head + "comment last\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_EQ(import_mesh(path).triangle_count(), 1u);
}

// Found by fuzz_mesh_openmesh: a face corner OpenMesh's OBJ reader cannot parse (a stray byte) came back as vertex
// handle -1, and the texture coordinate was written at index -1 (heap out of bounds under ASan). Now the corner's
// attributes are dropped: the file imports or is refused, never a write out of bounds.
TEST(HostileFiles, AnObjFaceWithAnUnparsableCornerWritesNothingOutOfBounds) {
  const auto path = scratch_dir() / "stray.obj";
  std::ofstream(path, std::ios::binary)
      << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n"
         "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
         "f 1/1/1 3/2/1 4/3/1 2/4/1\nf 5/1/1 6/2/1 \xb8 8/3/1 7/4/1\nf 1/1/1 2/2/1 6/3/1 5/4/1\n";
  try {
    EXPECT_GT(import_mesh(path).triangle_count(), 0u);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

// Found by fuzz_mesh_openmesh: OpenMesh's OBJ reader aborted the process (a failed assert in Debian's build) on a
// face whose first corner has no vertex index.
TEST(HostileFiles, AnObjFaceCornerWithoutAVertexIndexIsABadInputNotAnAbort) {
  const auto path = scratch_dir() / "slash.obj";
  std::ofstream(path) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf /1//1 2//1 3//1\n";
  EXPECT_NE(error_of([&] { import_mesh(path); }).find(path.string() + ": line 6: face corner '/1//1'"),
            std::string::npos);
}

// Found in review for this suite: a count near 2^64 / stride wrapped the accessor bounds check around and the
// positions vector threw std::length_error (not a vxp::Error).
TEST(HostileFiles, AGltfAccessorWithAHugeCountIsRefused) {
  // count * stride overflows 64 bits in a naive bounds check.
  const auto path = scratch_dir() / "huge.gltf";
  std::ofstream(path)
      << R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36,)"
         R"("uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],)"
         R"("bufferViews":[{"buffer":0,"byteLength":36}],)"
         R"("accessors":[{"bufferView":0,"componentType":5126,"count":1537228672809129302,"type":"VEC3"}],)"
         R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],)"
         R"("scenes":[{"nodes":[0]}]})";
  const std::string message = error_of([&] { import_mesh(path); });
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
}

// ---------------------------------------------------------------------------------------------------------------
// Packages

// Recomputes every checksum a writer would (sections, TOC, header), so a test can change one field and see the
// reader's structural check rather than a checksum mismatch.
void refresh_checksums(std::vector<std::byte>& bytes) {
  pkg::Header h;
  std::memcpy(&h, bytes.data(), sizeof h);
  for (std::uint64_t i = 0; i < h.toc_count; ++i) {
    pkg::TocEntry e;
    const std::uint64_t at = h.toc_offset + i * h.toc_entry_size;
    std::memcpy(&e, bytes.data() + at, sizeof e);
    e.checksum = checksum(std::span(bytes).subspan(e.offset, e.stored_size));
    std::memcpy(bytes.data() + at, &e, sizeof e);
  }
  h.toc_checksum = checksum(std::span(bytes).subspan(h.toc_offset, h.toc_count * h.toc_entry_size));
  std::memcpy(bytes.data(), &h, sizeof h);
  h.header_checksum = checksum(std::span(bytes).first(56));
  std::memcpy(bytes.data(), &h, sizeof h);
}

pkg::Header header_of(const std::vector<std::byte>& bytes) {
  pkg::Header h;
  std::memcpy(&h, bytes.data(), sizeof h);
  return h;
}

// The TOC entry of (kind, level) and its byte position.
std::pair<pkg::TocEntry, std::uint64_t> toc_entry(const std::vector<std::byte>& bytes, pkg::SectionKind kind,
                                                  std::uint32_t level) {
  const pkg::Header h = header_of(bytes);
  for (std::uint64_t i = 0; i < h.toc_count; ++i) {
    pkg::TocEntry e;
    const std::uint64_t at = h.toc_offset + i * h.toc_entry_size;
    std::memcpy(&e, bytes.data() + at, sizeof e);
    if (e.kind == static_cast<std::uint32_t>(kind) && e.level == level) return {e, at};
  }
  ADD_FAILURE() << "no such section";
  return {};
}

std::string verify_error(const fs::path& path) {
  return error_of([&] {
    const PackageReader reader(path);
    verify_package(reader);
  });
}

TEST(HostileFiles, ATocClaiming2To40EntriesIsRefusedBeforeAnyAllocation) {
  const auto path = scratch_dir() / "toc.vxp";
  write_sphere_package(path);
  auto bytes = read_file(path);
  pkg::Header h = header_of(bytes);
  h.toc_count = std::uint64_t(1) << 40;
  std::memcpy(bytes.data(), &h, sizeof h);
  h.header_checksum = checksum(std::span(bytes).first(56));
  std::memcpy(bytes.data(), &h, sizeof h);
  write_file(path, bytes);
  const std::string message = verify_error(path);
  EXPECT_NE(message.find(path.string() + ": table of contents"), std::string::npos) << message;
  EXPECT_NE(message.find("1099511627776 entries"), std::string::npos) << message;
}

TEST(HostileFiles, ALevelOf40IsRefused) {
  const auto path = scratch_dir() / "level.vxp";
  write_sphere_package(path);
  auto bytes = read_file(path);
  auto [entry, at] = toc_entry(bytes, pkg::SectionKind::lod_points, 5);
  entry.level = 40;
  std::memcpy(bytes.data() + at, &entry, sizeof entry);
  refresh_checksums(bytes);
  write_file(path, bytes);
  const std::string message = verify_error(path);
  EXPECT_NE(message.find("level 40 is outside 0..16"), std::string::npos) << message;
}

// The package at `path` with page_directory[level] replaced by `change(directory)` (stored uncompressed).
void rewrite_page_directory(const fs::path& path, std::uint32_t level,
                            const std::function<void(std::vector<std::byte>&)>& change) {
  const fs::path copy = path.parent_path() / ("copy-" + path.filename().string());
  {
    const PackageReader reader(path);
    const SectionInfo* directory = reader.find(pkg::SectionKind::page_directory, level);
    auto raw = reader.read(*directory);
    change(raw);
    PackageWriter writer(copy);
    writer.copy_from(reader, [&](const SectionInfo& s) { return &s != directory; });
    writer.add(pkg::SectionKind::page_directory, level, raw,
               {.codec = pkg::Codec::none, .item_count = directory->item_count});
    writer.commit();
  }
  fs::rename(copy, path);
}

TEST(HostileFiles, APageSizeOf0InAPageDirectoryIsRefused) {
  const auto path = scratch_dir() / "page0.vxp";
  write_sphere_package(path);
  rewrite_page_directory(path, 4, [](std::vector<std::byte>& raw) {
    PageDirectoryHeader directory;
    std::memcpy(&directory, raw.data(), sizeof directory);
    directory.page_size[1] = 0;
    std::memcpy(raw.data(), &directory, sizeof directory);
  });
  const std::string message = verify_error(path);
  EXPECT_NE(message.find("page_directory[4]"), std::string::npos) << message;
  EXPECT_NE(message.find("page size 0"), std::string::npos) << message;
}

TEST(HostileFiles, APageDirectoryClaiming2To40PagesIsRefused) {
  const auto path = scratch_dir() / "pages.vxp";
  write_sphere_package(path);
  rewrite_page_directory(path, 5, [](std::vector<std::byte>& raw) {
    PageDirectoryHeader directory;
    std::memcpy(&directory, raw.data(), sizeof directory);
    directory.page_count = std::uint64_t(1) << 40;
    std::memcpy(raw.data(), &directory, sizeof directory);
  });
  const std::string message = verify_error(path);
  EXPECT_NE(message.find("page_directory[5]: page count 1099511627776"), std::string::npos) << message;
}

// A zstd frame whose header declares `declared` bytes while it holds `content`: the Frame_Content_Size field is
// rewritten in place (the frame is written with a 4-byte field and no checksum, so only that field changes).
std::vector<std::byte> lying_zstd_frame(std::size_t content, std::uint32_t declared) {
  std::vector<std::byte> raw(content, std::byte{0});
  std::vector<std::byte> frame(ZSTD_compressBound(raw.size()));
  ZSTD_CCtx* cctx = ZSTD_createCCtx();
  ZSTD_CCtx_setParameter(cctx, ZSTD_c_checksumFlag, 0);
  const std::size_t n = ZSTD_compress2(cctx, frame.data(), frame.size(), raw.data(), raw.size());
  ZSTD_freeCCtx(cctx);
  frame.resize(n);
  const auto descriptor = std::to_integer<unsigned>(frame[4]);
  EXPECT_EQ(descriptor >> 6, 2u) << "expected a 4-byte content size field";
  const std::size_t at = 5 + ((descriptor & 0x20) ? 0 : 1) + std::array<int, 4>{0, 1, 2, 4}[descriptor & 3];
  std::memcpy(frame.data() + at, &declared, 4);
  return frame;
}

// A package whose lod_points[1] section is `stored` (zstd) with the given raw size in the TOC.
fs::path package_with_section(const fs::path& path, const std::vector<std::byte>& stored, std::uint64_t raw_size) {
  PackageWriter writer(path);
  Metadata metadata;
  metadata.source_file = "bomb";
  metadata.bounds_max = {1, 1, 1};
  metadata.grid.finest_level = 1;
  metadata.grid.voxel_size = 0.5;
  write_metadata(writer, metadata);
  SectionInfo section{pkg::SectionKind::lod_points,   1,   0, 0, raw_size, pkg::Codec::zstd, pkg::kSectionRequired, 0,
                      raw_size / sizeof(PointRecord), true};
  writer.add_encoded(section, stored);
  writer.commit();
  return path;
}

TEST(HostileFiles, ZstdSectionsThatLieAboutTheirSizeAreRefused) {
  const auto dir = scratch_dir();
  struct Case {
    const char* name;
    std::vector<std::byte> stored;
    std::uint64_t raw_size;
    const char* says;
  };
  const std::size_t mib = 1 << 20;
  const Case cases[] = {
      // Claims a small raw size; the frame declares (and holds) 64 MiB.
      {"small-claim", encode(pkg::Codec::zstd, std::vector<std::byte>(64 * mib)), 1000, "declares"},
      // Frame and TOC both claim 20 bytes; the frame holds 64 MiB (a bomb that the size check alone would pass).
      {"small-frame", lying_zstd_frame(64 * mib, 20), 20, "lod_points[1]"},
      // Frame and TOC claim 100 MiB; the frame holds 1 MiB.
      {"huge-frame", lying_zstd_frame(mib, 100 * mib), 100 * mib, "lod_points[1]"},
      // The TOC claims 2^40 bytes from a few hundred.
      {"huge-claim", encode(pkg::Codec::zstd, std::vector<std::byte>(4000)), std::uint64_t(1) << 40,
       "more than zstd can produce"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const auto path = package_with_section(dir / (std::string(c.name) + ".vxp"), c.stored, c.raw_size);
    const std::string message = verify_error(path);
    EXPECT_NE(message.find(path.string() + ": lod_points[1]"), std::string::npos) << message;
    EXPECT_NE(message.find(c.says), std::string::npos) << message;
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Outputs that cannot be written

// A tmpfs mounted on `dir` for the test's lifetime (root only; skipped elsewhere).
struct Tmpfs {
  fs::path dir;
  bool mounted = false;
  Tmpfs(const fs::path& at, const std::string& options) : dir(at) {
    fs::create_directories(dir);
    mounted = ::geteuid() == 0 && ::mount("tmpfs", dir.c_str(), "tmpfs", 0, options.c_str()) == 0;
  }
  void remount_read_only() {
    if (mounted) mounted = ::mount("tmpfs", dir.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, nullptr) == 0;
  }
  ~Tmpfs() {
    if (mounted) ::umount(dir.c_str());
  }
};

struct Converted {
  VoxelGridSet grids;
  SparseVoxelOctree svo;
};

const Converted& icosphere_grids() {
  static const Converted converted = [] {
    VoxelizeOptions options;
    options.level = 7;
    VoxelGridSet grids = voxelize(icosphere({0, 0, 0}, 1.0, 4), options, "icosphere");
    SparseVoxelOctree svo = octree_of(grids);
    return Converted{std::move(grids), std::move(svo)};
  }();
  return converted;
}

TEST(HostileFiles, AFullDiskIsAnEnvironmentErrorThatLeavesNoPartialFileAndKeepsTheOldOne) {
  Tmpfs disk(scratch_dir() / "disk", "size=128k");
  if (!disk.mounted) GTEST_SKIP() << "cannot mount a tmpfs (needs root): full-disk case not run";
  const auto& c = icosphere_grids();
  // An older, small package under the target name survives the failed write byte for byte.
  const fs::path package = disk.dir / "sphere.vxp";
  write_sphere_package(package, {.finest_level = 3, .coarsest_level = 1});
  const auto old_bytes = read_file(package);
  std::string message =
      error_of([&] { write_converted_package(c.svo, package_metadata(c.grids), {}, package); }, ErrorKind::environment);
  EXPECT_NE(message.find(package.string()), std::string::npos) << message;
  EXPECT_NE(message.find("No space left"), std::string::npos) << message;
  EXPECT_EQ(listing(disk.dir), std::vector<std::string>{"sphere.vxp"});
  EXPECT_EQ(read_file(package), old_bytes);

  // The voxelize stage's .vdb (found in hardening: OpenVDB's File::write ignored the failed stream, and a truncated
  // .vdb was renamed into place with exit code 0).
  const fs::path vdb = disk.dir / "sphere.vdb";
  message = error_of([&] { write_voxel_vdb(vdb, c.grids); }, ErrorKind::environment);
  EXPECT_NE(message.find(vdb.string()), std::string::npos) << message;
  EXPECT_EQ(listing(disk.dir), std::vector<std::string>{"sphere.vxp"});
}

TEST(HostileFiles, AReadOnlyOutputFolderIsAnEnvironmentErrorNamingTheFile) {
  Tmpfs folder(scratch_dir() / "ro", "size=1m");
  if (!folder.mounted) GTEST_SKIP() << "cannot mount a tmpfs (needs root): read-only folder case not run";
  folder.remount_read_only();
  if (!folder.mounted) GTEST_SKIP() << "cannot remount the tmpfs read-only";
  const auto& c = icosphere_grids();
  const fs::path package = folder.dir / "sphere.vxp", vdb = folder.dir / "sphere.vdb";
  std::string message =
      error_of([&] { write_converted_package(c.svo, package_metadata(c.grids), {}, package); }, ErrorKind::environment);
  EXPECT_NE(message.find(package.string()), std::string::npos) << message;
  EXPECT_NE(message.find("Read-only file system"), std::string::npos) << message;
  message = error_of([&] { write_voxel_vdb(vdb, c.grids); }, ErrorKind::environment);
  EXPECT_NE(message.find(vdb.string()), std::string::npos) << message;
  EXPECT_TRUE(listing(folder.dir).empty());
}

TEST(HostileFiles, PathsWithOddCharactersWorkEndToEndAndErrorsQuoteThemAsTheyAre) {
  const fs::path dir = scratch_dir() / "odd dir ü 空 $HOME 'q' \"dq\" %s %n \\ \t;|&*?[x]\nline";
  fs::create_directories(dir);
  // A mesh, its voxels and its package, each at a path with those characters.
  const fs::path mesh = dir / "-leading dash ü.obj";
  {
    std::ofstream out(mesh);
    const TriangleSoup soup = box({0, 0, 0}, {1, 2, 3});
    for (const auto& p : soup.corners) out << "v " << p[0] << " " << p[1] << " " << p[2] << "\n";
    for (std::size_t t = 0; t < soup.triangle_count(); ++t)
      out << "f " << 3 * t + 1 << " " << 3 * t + 2 << " " << 3 * t + 3 << "\n";
  }
  VoxelizeOptions options;
  options.level = 5;
  const VoxelGridSet grids = voxelize(import_mesh(mesh), options, mesh.string());
  const fs::path vdb = dir / "voxels 空.vdb", package = dir / "package %s ü.vxp";
  write_voxel_vdb(vdb, grids);
  const VoxelGridSet back = read_voxel_vdb(vdb);
  write_converted_package(octree_of(back), package_metadata(back), {}, package);
  const PackageReader reader(package);
  EXPECT_GT(verify_package(reader), 0u);
  EXPECT_EQ(listing(dir).size(), 3u);
  // A damaged file at such a path: the message carries the path verbatim.
  auto bytes = read_file(package);
  const SectionInfo first = PackageReader(package).sections().front();
  bytes[first.offset + first.stored_size / 2] ^= std::byte{1};
  write_file(package, bytes);
  EXPECT_NE(verify_error(package).find(package.string()), std::string::npos);
  const fs::path missing = dir / "missing\n.obj";
  EXPECT_NE(error_of([&] { import_mesh(missing); }).find(missing.string()), std::string::npos);
}

// ---------------------------------------------------------------------------------------------------------------
// Every byte of a package checked (issue 25): header, TOC and sections by their checksums, the padding between them
// by `vxp inspect --verify`'s zero check.

// A package as `vxp convert` writes it (every section kind it writes), made once per process. Level 5: small
// sections, so that padding is a few percent of the file as in the packages the issue's mutations hit.
const fs::path& converted_package() {
  static const fs::path path = [] {
    const auto dir = fs::temp_directory_path() / "vxp-tests" / "hardening-packages";
    fs::create_directories(dir);
    const auto p = dir / ("icosphere-L5-" + std::to_string(::getpid()) + ".vxp");
    VoxelizeOptions options;
    options.level = 5;
    const VoxelGridSet grids = voxelize(icosphere({0, 0, 0}, 1.0, 3), options, "icosphere");
    write_converted_package(octree_of(grids), package_metadata(grids), {}, p);
    return p;
  }();
  return path;
}

// What `vxp inspect --verify` does (tools/cli/command_inspect.cpp): open, summarise, verify.
void inspect_and_verify(const fs::path& path) {
  const PackageReader reader(path);
  (void)format_inspection(inspect_package(reader));
  verify_package(reader);
}

// The byte ranges of a package that are padding: between the header, the sections and the TOC.
std::vector<std::pair<std::uint64_t, std::uint64_t>> padding_of(const fs::path& path) {
  const PackageReader reader(path);
  std::vector<SectionInfo> sections = reader.sections();
  std::sort(sections.begin(), sections.end(), [](const auto& a, const auto& b) { return a.offset < b.offset; });
  std::vector<std::pair<std::uint64_t, std::uint64_t>> gaps;
  std::uint64_t at = pkg::kHeaderSize;
  for (const auto& s : sections) {
    if (s.offset > at) gaps.emplace_back(at, s.offset);
    at = s.offset + s.stored_size;
  }
  const std::uint64_t toc = header_of(read_file(path)).toc_offset;
  if (toc > at) gaps.emplace_back(at, toc);
  return gaps;
}

TEST(HostileFiles, TheWriterFillsThePaddingWithZerosAndAnUndamagedPackageVerifies) {
  const fs::path& path = converted_package();
  const auto bytes = read_file(path);
  const auto gaps = padding_of(path);
  ASSERT_FALSE(gaps.empty());
  const std::vector<SectionInfo> sections = PackageReader(path).sections();
  for (const auto& gap : gaps) {
    const auto [begin, end] = gap;
    // An empty section is followed by an alignment's worth of zeros (package_writer.cpp: keeps offsets apart).
    const bool after_empty = std::any_of(sections.begin(), sections.end(), [&](const SectionInfo& s) {
      return s.stored_size == 0 && s.offset == gap.first;
    });
    EXPECT_LT(end - begin, (after_empty ? 2 : 1) * pkg::kSectionAlignment) << "a gap wider than alignment at " << begin;
    for (std::uint64_t i = begin; i < end; ++i) ASSERT_EQ(bytes[i], std::byte{0}) << "padding byte " << i;
  }
  EXPECT_NO_THROW(inspect_and_verify(path));
}

TEST(HostileFiles, ANonZeroByteInAnyPaddingGapIsFoundByVerifyNamingItsOffset) {
  const fs::path& path = converted_package();
  const auto good = read_file(path);
  const auto damaged = scratch_dir() / "padding.vxp";
  std::mt19937_64 rng(7);
  for (const auto& [begin, end] : padding_of(path)) {
    auto bytes = good;
    const std::uint64_t at = begin + rng() % (end - begin);
    bytes[at] = std::byte{0x5a};
    write_file(damaged, bytes);
    // Opening and reading every section still work (no checksum covers padding)...
    EXPECT_NO_THROW({
      const PackageReader reader(damaged);
      for (const auto& s : reader.sections()) (void)reader.stored(s);
    });
    // ...and the verification names the byte.
    const std::string message = error_of([&] { inspect_and_verify(damaged); });
    EXPECT_NE(message.find(damaged.string() + ": padding after "), std::string::npos) << message;
    EXPECT_NE(message.find("byte " + std::to_string(at) + " is 0x5a"), std::string::npos) << message;
  }
}

// 400 random mutations of a converted package, of the kinds a fuzzer or a bad disk makes (bit flips, bytes and runs
// overwritten, bytes inserted, deleted, appended, cut off, runs copied from elsewhere in the file): every one is a
// bad_input naming the file. Before the padding check 8 of 400 passed (each had changed only padding).
TEST(HostileFiles, FourHundredRandomMutationsOfAPackageAreEachRefusedByVerify) {
  const fs::path& path = converted_package();
  const auto good = read_file(path);
  const auto gaps = padding_of(path);
  const auto damaged = scratch_dir() / "mutated.vxp";
  std::mt19937_64 rng(25);
  auto below = [&](std::uint64_t n) { return n == 0 ? 0 : rng() % n; };
  auto random_bytes = [&](std::uint64_t n) {
    std::vector<std::byte> out(n);
    for (auto& b : out) b = std::byte(rng() & 0xff);
    return out;
  };
  const char* const kinds[] = {"bit flip",      "byte set", "run overwritten", "bytes inserted",
                               "bytes deleted", "appended", "truncated",       "run copied"};
  std::map<std::string, int> by_kind;
  int undetected = 0, in_padding = 0;
  for (int i = 0; i < 400; ++i) {
    auto bytes = good;
    const int kind = static_cast<int>(i % 8);
    std::uint64_t at = below(bytes.size());
    switch (kind) {
      case 0:
        bytes[at] ^= std::byte(1u << below(8));
        break;
      case 1:
        bytes[at] ^= std::byte(1 + below(255));
        break;
      case 2: {
        const std::uint64_t n = std::min<std::uint64_t>(2 + below(15), bytes.size() - at);
        const auto run = random_bytes(n);
        std::copy(run.begin(), run.end(), bytes.begin() + static_cast<long>(at));
        break;
      }
      case 3: {
        const auto run = random_bytes(1 + below(64));
        bytes.insert(bytes.begin() + static_cast<long>(at), run.begin(), run.end());
        break;
      }
      case 4: {
        const std::uint64_t n = std::min<std::uint64_t>(1 + below(64), bytes.size() - at);
        bytes.erase(bytes.begin() + static_cast<long>(at), bytes.begin() + static_cast<long>(at + n));
        break;
      }
      case 5: {
        const auto run = random_bytes(1 + below(64));
        bytes.insert(bytes.end(), run.begin(), run.end());
        at = good.size();
        break;
      }
      case 6:
        bytes.resize(at);
        break;
      case 7: {
        const std::uint64_t n = 1 + below(64), from = below(bytes.size() - n);
        at = below(bytes.size() - n);
        std::copy_n(good.begin() + static_cast<long>(from), n, bytes.begin() + static_cast<long>(at));
        break;
      }
    }
    if (bytes == good) continue;  // a copy onto equal bytes: no mutation
    for (const auto& [begin, end] : gaps) in_padding += kind <= 2 && at >= begin && at < end;
    ++by_kind[kinds[kind]];
    write_file(damaged, bytes);
    try {
      inspect_and_verify(damaged);
      ++undetected;
      ADD_FAILURE() << kinds[kind] << " at byte " << at << " (mutation " << i << ") was not detected";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::bad_input) << e.what();
      EXPECT_NE(std::string(e.what()).find(damaged.string()), std::string::npos) << e.what();
    }
  }
  int mutations = 0;
  for (const auto& [kind, n] : by_kind) mutations += n;
  std::cout << "mutations of a " << good.size() << "-byte package: " << mutations << " (" << in_padding
            << " of them in padding), " << undetected << " undetected\n";
  EXPECT_GE(mutations, 390);
  EXPECT_EQ(undetected, 0);
}

}  // namespace
}  // namespace vxp::test
