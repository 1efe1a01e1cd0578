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

// The whole file (the walks parse from memory: tellg on an ifstream costs a system call each time).
inline std::string file_contents(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

}  // namespace vxp::detail
