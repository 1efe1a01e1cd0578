// An enum's names, for to_string and parse functions that share one table.
#pragma once

#include <array>
#include <string>
#include <utility>

#include "vxp/formats/error.h"

namespace vxp {

template <typename Enum, std::size_t N>
using NameTable = std::array<std::pair<Enum, const char*>, N>;

template <typename Enum, std::size_t N>
const char* name_of(const NameTable<Enum, N>& names, Enum value) {
  for (const auto& [v, name] : names)
    if (v == value) return name;
  return "?";
}

// The value named `text`; throws vxp::Error (usage) "WHAT 'text': expected a, b or c" otherwise.
template <typename Enum, std::size_t N>
Enum parse_named(const NameTable<Enum, N>& names, const std::string& text, const char* what) {
  std::string expected;
  for (std::size_t i = 0; i < N; ++i) {
    if (text == names[i].second) return names[i].first;
    expected += (i == 0 ? "" : i + 1 == N ? " or " : ", ") + std::string(names[i].second);
  }
  throw Error(ErrorKind::usage, std::string(what) + " '" + text + "': expected " + expected);
}

}  // namespace vxp
