// The materials section (SPEC.md 8.7, format 2.2): the glTF metallic-roughness table round-trips exactly through
// a package, a package without it reads as having none, and damaged tables are refused naming the material and key.
#include <gtest/gtest.h>

#include "test_support.h"
#include "vxp/formats/error.h"
#include "vxp/formats/materials.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"

namespace vxp {
namespace {

std::vector<MaterialParameters> two_materials() {
  MaterialParameters rough, shiny;
  rough.name = "rough dielectric";
  rough.base_color_factor = {0.8f, 0.1f, 0.1f, 1.0f};
  rough.metallic = 0.0f;
  rough.roughness = 0.9f;
  shiny.name = "glowing metal";
  shiny.base_color_factor = {0.9f, 0.7f, 0.3f, 0.5f};
  shiny.metallic = 1.0f;
  shiny.roughness = 0.1234567f;  // a float no short decimal spells: it must come back bit for bit
  shiny.emissive = {0.25f, 0.5f, 1.0f / 3.0f};
  return {rough, shiny};
}

// Decodes `text` as a materials section of `count` materials and returns the error message ("" if it decoded).
std::string decode_error(const std::string& text, std::uint64_t count = 1) {
  try {
    decode_materials(test::bytes_of(text), count, "materials");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_input);
    return e.what();
  }
  return "";
}

TEST(Materials, RoundTripThroughAPackageExactly) {
  const auto path = test::scratch_dir() / "materials.vxp";
  const auto written = two_materials();
  {
    PackageWriter writer(path);
    write_materials(writer, written);
    writer.commit();
  }
  const PackageReader reader(path);
  const SectionInfo* section = reader.find(pkg::SectionKind::materials);
  ASSERT_NE(section, nullptr);
  EXPECT_EQ(section->item_count, 2u);
  const auto read = read_materials(reader);
  ASSERT_TRUE(read.has_value());
  EXPECT_EQ(*read, written);
}

TEST(Materials, APackageWithoutTheSectionHasNone) {
  const auto path = test::scratch_dir() / "none.vxp";
  test::write_sphere_package(path);
  EXPECT_FALSE(read_materials(PackageReader(path)).has_value());
}

TEST(Materials, EncodingRefusesParametersOutsideTheirRanges) {
  auto materials = two_materials();
  materials[1].roughness = 1.5f;
  EXPECT_THROW(encode_materials(materials), Error);
  materials = two_materials();
  materials[0].emissive[2] = -0.1f;
  EXPECT_THROW(encode_materials(materials), Error);
}

TEST(Materials, DamagedTablesAreRefusedNamingTheMaterialAndTheKey) {
  const std::string good =
      R"({"materials": [{"name": "m", "base_color_factor": [1, 1, 1, 1], "metallic": 0.5, "roughness": 0.5,
                          "emissive": [0, 0, 0], "unknown key": "ignored"}]})";
  EXPECT_EQ(decode_error(good), "");
  EXPECT_NE(decode_error(good, 2).find("1 materials, the TOC says 2"), std::string::npos);
  EXPECT_NE(decode_error("not json").find("not valid JSON"), std::string::npos);
  EXPECT_NE(decode_error(R"({"other": []})").find("no 'materials' array"), std::string::npos);
  std::string no_roughness = good;
  no_roughness.replace(no_roughness.find("\"roughness\""), 11, "\"roughnesz\"");
  EXPECT_NE(decode_error(no_roughness).find("material 0 has no 'roughness'"), std::string::npos);
  std::string metallic_high = good;
  metallic_high.replace(metallic_high.find("0.5"), 3, "1.5");
  EXPECT_NE(decode_error(metallic_high).find("material 0: 'metallic' is not a number in [0, 1]"), std::string::npos);
  std::string emissive_short = good;
  emissive_short.replace(emissive_short.find("[0, 0, 0]"), 9, "[0, 0]");
  EXPECT_NE(decode_error(emissive_short).find("'emissive' 3"), std::string::npos);
  std::string deep = R"({"materials": [{"name": "m", "x": )" + std::string(40, '[') + std::string(40, ']') + "}]}";
  EXPECT_NE(decode_error(deep).find("nested deeper"), std::string::npos);
}

}  // namespace
}  // namespace vxp
