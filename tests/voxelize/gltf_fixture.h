// Writes small glTF files for the tests: a JSON document plus one .bin buffer, built from plain arrays.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace vxp::test {

struct GltfBuilder {
  std::vector<unsigned char> bin;
  nlohmann::json doc = {{"asset", {{"version", "2.0"}}},
                        {"buffers", nlohmann::json::array()},
                        {"bufferViews", nlohmann::json::array()},
                        {"accessors", nlohmann::json::array()}};

  // Appends data as a buffer view + accessor; returns the accessor index.
  int add_floats(const std::vector<float>& values, int components, const char* type) {
    const std::size_t offset = bin.size();
    bin.resize(offset + values.size() * 4);
    std::memcpy(bin.data() + offset, values.data(), values.size() * 4);
    doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size() * 4}});
    nlohmann::json accessor = {{"bufferView", doc["bufferViews"].size() - 1},
                               {"componentType", 5126},
                               {"count", values.size() / components},
                               {"type", type}};
    if (components == 3) {  // POSITION needs min and max
      std::vector<float> lo(3, 1e30f), hi(3, -1e30f);
      for (std::size_t i = 0; i < values.size(); ++i) {
        lo[i % 3] = std::min(lo[i % 3], values[i]);
        hi[i % 3] = std::max(hi[i % 3], values[i]);
      }
      accessor["min"] = lo;
      accessor["max"] = hi;
    }
    doc["accessors"].push_back(accessor);
    return static_cast<int>(doc["accessors"].size()) - 1;
  }
  int add_indices(const std::vector<std::uint32_t>& indices) {
    const std::size_t offset = bin.size();
    bin.resize(offset + indices.size() * 4);
    std::memcpy(bin.data() + offset, indices.data(), indices.size() * 4);
    doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", indices.size() * 4}});
    doc["accessors"].push_back({{"bufferView", doc["bufferViews"].size() - 1},
                                {"componentType", 5125},
                                {"count", indices.size()},
                                {"type", "SCALAR"}});
    return static_cast<int>(doc["accessors"].size()) - 1;
  }
  std::filesystem::path write(const std::filesystem::path& gltf) {
    const auto bin_path = gltf.parent_path() / (gltf.stem().string() + ".bin");
    std::ofstream(bin_path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bin.data()), static_cast<std::streamsize>(bin.size()));
    doc["buffers"] = nlohmann::json::array({{{"uri", bin_path.filename().string()}, {"byteLength", bin.size()}}});
    std::ofstream(gltf) << doc.dump(1);
    return gltf;
  }
};

}  // namespace vxp::test
