#include "tools/mesh_import/ply_check.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <set>
#include <sstream>
#include <vector>

namespace vxp::detail {
namespace {

struct Property {
  std::string name, type;
  bool list = false;
  std::string count_type;  // a list's count type
  int line = 0;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

struct Header {
  std::string format;
  std::vector<Element> elements;
  std::size_t ascii_body = 0;   // just after the end_header keyword: OpenMesh's >> reads on from there
  std::size_t binary_body = 0;  // where OpenMesh's binary reader seeks to (see read_header)
};

bool is_float_type(const std::string& t) { return t == "float" || t == "double" || t == "float32" || t == "float64"; }

// Which channel of a vertex colour a property is (0..3), or -1.
int colour_channel(const std::string& name) {
  static const char* names[4][2] = {
      {"red", "diffuse_red"}, {"green", "diffuse_green"}, {"blue", "diffuse_blue"}, {"alpha", "diffuse_alpha"}};
  for (int c = 0; c < 4; ++c)
    if (name == names[c][0] || name == names[c][1]) return c;
  return -1;
}

float srgb_to_linear(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

// A colour value of `type` as a [0, 1] channel (see ply_check.h).
float colour_value(const std::string& type, double value, int channel) {
  double unit = value;
  if (!is_float_type(type)) unit = value / (type == "ushort" || type == "uint16" ? 65535.0 : 255.0);
  if (channel == 3 || is_float_type(type)) return static_cast<float>(std::clamp(unit, 0.0, 1.0));
  return srgb_to_linear(unit);
}

// The colour channels of a vertex element, by property index (-1 where not a colour); false without r, g and b.
bool colour_layout(const Element& element, std::vector<int>& channel) {
  channel.clear();
  int seen = 0;
  for (const Property& p : element.properties) {
    const int c = p.list ? -1 : colour_channel(p.name);
    channel.push_back(c);
    if (c >= 0 && c < 3) seen |= 1 << c;
  }
  return seen == 7;
}

std::size_t type_bytes(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "double" || t == "float64") return 8;
  return 4;
}

// A whole whitespace-separated token as C++'s >> into a float reads it: [+-] digits [. digits] [e [+-] digits],
// and within a float's range (beyond it >> fails and the stream reads nothing more).
bool is_float_token(const std::string& t) {
  std::size_t i = t[0] == '+' || t[0] == '-' ? 1 : 0;
  std::size_t digits = 0;
  while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i, ++digits;
  if (i < t.size() && t[i] == '.')
    for (++i; i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]));) ++i, ++digits;
  if (digits == 0) return false;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    std::size_t exponent = 0;
    while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i, ++exponent;
    if (exponent == 0) return false;
  }
  return i == t.size() && std::isfinite(std::strtof(t.c_str(), nullptr));
}

// The header against the PLY grammar (format, comment, obj_info, element NAME COUNT, property TYPE NAME, property
// list TYPE TYPE NAME, end_header), and what OpenMesh's reader cannot read as the file means it. OpenMesh's header
// parser loops forever without an end_header line or on a garbled format line, and crashed (SEGV) on a property
// before any element (all three found by fuzz_mesh_openmesh, issue 8).
std::optional<std::string> read_header(const std::string& bytes, Header& header) {
  static const std::set<std::string> types = {"char",  "uchar",  "short",   "ushort", "int",   "uint",
                                              "float", "double", "int8",    "uint8",  "int16", "uint16",
                                              "int32", "uint32", "float32", "float64"};
  std::size_t at = bytes.find('\n');
  if (at == std::string::npos) return "the PLY header has no end_header line";
  ++at;
  // Where OpenMesh's stream stands after each header line: after a comment (read with getline) at the next line's
  // start, otherwise just after the line's last word.
  std::size_t stream_at = at;
  bool after_comment = false;
  for (int number = 2; at < bytes.size(); ++number) {
    std::size_t end = bytes.find('\n', at);
    const std::size_t next = end == std::string::npos ? bytes.size() : end + 1;
    if (end == std::string::npos) end = bytes.size();
    std::string line = bytes.substr(at, end - at);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string word; words >> word;) w.push_back(word);
    const std::string where = "line " + std::to_string(number) + ": ";
    if (w.empty()) return where + "empty header line";
    const std::string& key = w[0];
    if (key == "end_header") {
      header.ascii_body = at + line.find("end_header") + 10;
      // OpenMesh seeks back to where its stream stood before reading "end_header" and skips 12 bytes (14 after
      // "\r\n"): "\nend_header\n" when a word ended the line before, but one byte into the data after a comment
      // line (OpenMesh 9 then read shifted values: no triangles, or garbage).
      if (header.format != "ascii" && after_comment)
        return where +
               "a comment just before end_header: OpenMesh's binary PLY reader then starts one byte into "
               "the data (move the comment above the elements)";
      const bool crlf = stream_at + 1 < bytes.size() && bytes[stream_at] == '\r' && bytes[stream_at + 1] == '\n';
      header.binary_body = stream_at + (crlf ? 14 : 12);
      return std::nullopt;
    }
    after_comment = key == "comment";
    if (key == "comment") {
      stream_at = next;
      at = next;
      continue;
    }
    stream_at = at + line.find_last_not_of(" \t\r\v\f") + 1;
    at = next;
    if (key == "obj_info") continue;
    bool ok = false;
    if (number == 2 && key != "format") return where + "the PLY header must start with its format line";
    if (key == "property" && header.elements.empty()) return where + "a property before any element";
    if (key == "format") {
      // The version too: OpenMesh reads it with >> into a float, and where that fails ("\xe11.0", found by
      // fuzz_mesh_openmesh) its stream reads nothing more and the header loop never meets end_header (a hang).
      ok = w.size() == 3 && (w[1] == "ascii" || w[1] == "binary_little_endian" || w[1] == "binary_big_endian") &&
           is_float_token(w[2]);
      if (ok) header.format = w[1];
    } else if (key == "element") {
      ok = w.size() == 3 && w[2].find_first_not_of("0123456789") == std::string::npos && w[2].size() <= 19;
      if (ok) {
        const std::uint64_t count = std::strtoull(w[2].c_str(), nullptr, 10);
        // OpenMesh reads the count into 32 bits.
        if (count > UINT32_MAX) return where + "element " + w[1] + " counts " + w[2] + ", more than 2^32 - 1";
        for (const Element& e : header.elements)
          if (e.name == w[1] && (w[1] == "vertex" || w[1] == "face")) return where + "a second '" + w[1] + "' element";
        header.elements.push_back({w[1], count, {}});
      }
    } else if (key == "property") {
      Element& element = header.elements.back();
      if (w.size() == 3 && types.count(w[1])) {
        ok = true;
        element.properties.push_back({w[2], w[1], false, "", number});
      } else if (w.size() == 5 && w[1] == "list" && types.count(w[2]) && types.count(w[3])) {
        ok = true;
        // OpenMesh reads a list only as a face's vertex indices; any other list it skips as one value, and every
        // value after it would be misread.
        if (element.name != "face" || (w[4] != "vertex_indices" && w[4] != "vertex_index"))
          return where + "a list property '" + w[4] + "' in element " + element.name +
                 ": only a face's vertex_indices can be a list here";
        element.properties.push_back({w[4], w[3], true, w[2], number});
      }
    }
    if (!ok) return where + "not a PLY header line: '" + line.substr(0, 80) + "'";
  }
  return "the PLY header has no end_header line";
}

bool is_integer_token(const std::string& t, bool sign_allowed) {
  const std::size_t i = sign_allowed && (t[0] == '+' || t[0] == '-') ? 1 : 0;
  return i < t.size() && t.size() - i <= 10 && t.find_first_not_of("0123456789", i) == std::string::npos &&
         std::strtoll(t.c_str() + i, nullptr, 10) <= INT64_C(4294967295);
}

// The body of an ASCII file, token by token as OpenMesh's read_ascii extracts it: one value a property, a face's
// vertex_indices as a count and that many indices; vertices and faces only (OpenMesh stops after the faces). Each
// value must be a number of its property's kind, so that every extraction takes the whole token: "-1.000000" read
// as a corner count is 4294967295 corners, and OpenMesh pushed that many before the importer saw the face
// (std::bad_alloc, found by fuzz_mesh_openmesh). A count must also fit in the bytes that follow it.
std::optional<FileProblem> ascii_body_problem(const std::string& bytes, const Header& header,
                                              std::vector<std::array<float, 4>>* colours) {
  std::size_t at = header.ascii_body;
  auto next_token = [&](std::string& token, std::size_t& token_at) {
    while (at < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[at]))) ++at;
    token_at = at;
    while (at < bytes.size() && !std::isspace(static_cast<unsigned char>(bytes[at]))) ++at;
    token.assign(bytes, token_at, at - token_at);
    return !token.empty();
  };
  std::string token;
  std::size_t token_at = 0;
  std::vector<int> channel;
  for (const Element& element : header.elements) {
    const bool with_colour = colours && element.name == "vertex" && colour_layout(element, channel);
    // Grown vertex by vertex: the header's count is not believed before the values are there.
    if (with_colour) colours->clear();
    for (std::uint64_t i = 0; i < element.count && !element.properties.empty(); ++i) {
      const std::string where = element.name + " " + std::to_string(i);
      if (with_colour) colours->push_back({1, 1, 1, 1});
      for (std::size_t pi = 0; pi < element.properties.size(); ++pi) {
        const Property& p = element.properties[pi];
        const std::string what = p.list ? "its corner count" : "property '" + p.name + "' (" + p.type + ")";
        if (!next_token(token, token_at)) return FileProblem{where, "expected " + what + ", found the end of the file"};
        if (!p.list) {
          const bool ok = is_float_type(p.type) ? is_float_token(token) : is_integer_token(token, true);
          if (!ok)
            return FileProblem{where, "expected " + what +
                                          (is_float_type(p.type) ? ", a number a float holds" : ", an integer") +
                                          ", found " + quoted(token)};
          if (with_colour && channel[pi] >= 0)
            (*colours)[i][channel[pi]] = colour_value(p.type, std::strtod(token.c_str(), nullptr), channel[pi]);
          continue;
        }
        if (!is_integer_token(token, false))
          return FileProblem{where, "expected its corner count, found " + quoted(token)};
        const std::uint64_t corners = std::strtoull(token.c_str(), nullptr, 10);
        const std::uint64_t after = bytes.size() - at, room = after / 2;  // a separator and a digit a corner
        if (corners > room)
          return FileProblem{where, "the corner count " + quoted(token) + " reads as " + std::to_string(corners) +
                                        " corners; the " + std::to_string(after) + " bytes after it hold at most " +
                                        std::to_string(room) + " (2 bytes a corner)"};
        for (std::uint64_t k = 0; k < corners; ++k) {
          if (!next_token(token, token_at) || !is_integer_token(token, false))
            return FileProblem{where, "corner " + std::to_string(k) + " of " + std::to_string(corners) +
                                          ": expected a vertex index, found " +
                                          (token.empty() ? std::string("the end of the file") : quoted(token))};
        }
      }
    }
    if (element.name == "face") break;
  }
  return std::nullopt;
}

// One binary value of `type` at `p` (the bytes are there: the caller checked the element's size).
double binary_value(const char* p, const std::string& type, bool big_endian) {
  const std::size_t n = type_bytes(type);
  unsigned char b[8];
  for (std::size_t k = 0; k < n; ++k) b[k] = static_cast<unsigned char>(p[big_endian ? n - 1 - k : k]);
  auto as = [&](auto value) {  // little-endian bytes (this machine's order: x86-64, aarch64) into `value`
    std::memcpy(&value, b, sizeof value);
    return static_cast<double>(value);
  };
  if (type == "char" || type == "int8") return as(std::int8_t{});
  if (type == "uchar" || type == "uint8") return as(std::uint8_t{});
  if (type == "short" || type == "int16") return as(std::int16_t{});
  if (type == "ushort" || type == "uint16") return as(std::uint16_t{});
  if (type == "int" || type == "int32") return as(std::int32_t{});
  if (type == "uint" || type == "uint32") return as(std::uint32_t{});
  if (type == "float" || type == "float32") return as(float{});
  return as(double{});
}

// The body of a binary file: fixed-size vertices (and other elements before the faces) against the bytes left,
// then each face's corner count, read in the file's byte order as OpenMesh's readInteger does, against the bytes
// after it.
std::optional<FileProblem> binary_body_problem(const std::string& bytes, const Header& header,
                                               std::vector<std::array<float, 4>>* colours) {
  const bool big_endian = header.format == "binary_big_endian";
  std::size_t at = std::min(header.binary_body, bytes.size());
  auto read_count = [&](const std::string& type, std::uint64_t& value) {
    const std::size_t n = type_bytes(type);
    if (bytes.size() - at < n) return false;
    std::uint64_t v = 0;
    for (std::size_t b = 0; b < n; ++b) {
      const std::uint64_t byte = static_cast<unsigned char>(bytes[at + (big_endian ? b : n - 1 - b)]);
      v = (v << 8) | byte;
    }
    at += n;
    // A signed count reads as its unsigned 32 bits (readInteger into an unsigned int).
    const bool is_signed =
        type == "char" || type == "int8" || type == "short" || type == "int16" || type == "int" || type == "int32";
    if (is_signed && n < 4 && (v >> (8 * n - 1)) != 0) v |= ~((std::uint64_t(1) << (8 * n)) - 1);
    value = v & 0xffffffffu;
    return true;
  };
  for (const Element& element : header.elements) {
    if (element.name != "face") {
      std::uint64_t size = 0;
      for (const Property& p : element.properties) size += type_bytes(p.type);
      const std::uint64_t left = bytes.size() - at;
      if (size > 0 && element.count > left / size)
        return FileProblem{element.name, "the header claims " + std::to_string(element.count) + " of " +
                                             std::to_string(size) + " bytes each; the " + std::to_string(left) +
                                             " bytes left hold at most " + std::to_string(left / size)};
      std::vector<int> channel;
      if (colours && element.name == "vertex" && colour_layout(element, channel)) {
        colours->assign(element.count, {1, 1, 1, 1});
        for (std::uint64_t i = 0; i < element.count; ++i) {
          std::size_t offset = at + i * size;
          for (std::size_t pi = 0; pi < element.properties.size(); ++pi) {
            const Property& p = element.properties[pi];
            if (channel[pi] >= 0)
              (*colours)[i][channel[pi]] =
                  colour_value(p.type, binary_value(bytes.data() + offset, p.type, big_endian), channel[pi]);
            offset += type_bytes(p.type);
          }
        }
      }
      at += element.count * size;
      continue;
    }
    for (std::uint64_t i = 0; i < element.count; ++i) {
      const std::string where = "face " + std::to_string(i);
      for (const Property& p : element.properties) {
        if (!p.list) {
          if (bytes.size() - at < type_bytes(p.type))
            return FileProblem{where, "expected property '" + p.name + "', found the end of the file"};
          at += type_bytes(p.type);
          continue;
        }
        std::uint64_t corners = 0;
        if (!read_count(p.count_type, corners))
          return FileProblem{where, "expected its corner count, found the end of the file"};
        const std::uint64_t after = bytes.size() - at, size = type_bytes(p.type);
        if (corners > after / size)
          return FileProblem{where, "the corner count reads as " + std::to_string(corners) + " corners; the " +
                                        std::to_string(after) + " bytes after it hold at most " +
                                        std::to_string(after / size) + " (" + std::to_string(size) +
                                        " bytes a corner)"};
        at += corners * size;
      }
    }
    break;
  }
  return std::nullopt;
}

}  // namespace

std::optional<FileProblem> ply_problem(const std::filesystem::path& path, PlyContents* contents) {
  const std::string bytes = file_contents(path);
  // OpenMesh reads a file whose first line is "ply" or "PLY" after trimming white space (std::isspace) from both
  // ends; anything else it refuses itself. Trimmed only of " \t" here, "\rply" was left to OpenMesh, whose header
  // loop then never ended (found by fuzz_mesh_openmesh, issue 25).
  std::string first = bytes.substr(0, bytes.find('\n'));
  while (!first.empty() && std::isspace(static_cast<unsigned char>(first.back()))) first.pop_back();
  const std::size_t lead = first.find_first_not_of(" \t\n\v\f\r");
  if (lead == std::string::npos || (first.substr(lead) != "ply" && first.substr(lead) != "PLY")) return std::nullopt;
  Header header;
  if (auto problem = read_header(bytes, header)) return FileProblem{"header", *problem};
  std::vector<std::array<float, 4>>* colours = contents ? &contents->colours : nullptr;
  if (contents)
    for (const Element& e : header.elements)
      if (e.name == "edge") contents->edges += e.count;
  return header.format == "ascii" ? ascii_body_problem(bytes, header, colours)
                                  : binary_body_problem(bytes, header, colours);
}

}  // namespace vxp::detail
