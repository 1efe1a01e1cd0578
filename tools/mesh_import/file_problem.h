// Shared by the pre-checks that walk a mesh file before OpenMesh reads it (OFF in import_openmesh.cpp, PLY in
// ply_check.cpp): what they report, how they quote the file, and the file itself in memory.
#pragma once

#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace vxp::detail {

// What is wrong with a file, and where: an element ("header", "vertex 7", "face 2") and what was expected.
struct FileProblem {
  std::string where;
  std::string what;
};

// A piece of the file for a message: at most 40 bytes, bytes that are not printable ASCII as '?'.
inline std::string quoted(std::string text) {
  if (text.size() > 40) text = text.substr(0, 40) + "...";
  for (auto& c : text)
    if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
  return "'" + text + "'";
}

// The whole file (the walks parse from memory: tellg on an ifstream costs a system call each time), in one read
// of the size the file has: a character at a time through istreambuf_iterator was a tenth of fuzz_mesh_gltf's
// time (issue 25). A stream without a size (a pipe) is read to its end.
inline std::string file_contents(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary | std::ios::ate);
  const std::streamoff size = file ? static_cast<std::streamoff>(file.tellg()) : -1;
  if (size < 0) {
    file.clear();
    file.seekg(0);
    return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
  }
  std::string bytes(static_cast<std::size_t>(size), '\0');
  file.seekg(0);
  file.read(bytes.data(), size);
  bytes.resize(static_cast<std::size_t>(file.gcount()));
  return bytes;
}

}  // namespace vxp::detail
