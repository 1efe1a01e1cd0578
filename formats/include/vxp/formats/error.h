// Errors of every vxp module: a kind that decides the command's exit code, and a message that names
// the file, the section or element, and what was expected.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace vxp {

// The numeric values are the exit codes of the `vxp` command (README, "Exit codes").
enum class ErrorKind : int {
  usage = 1,        // the command line asks for something impossible
  bad_input = 2,    // a file, its format or a value in it is wrong
  environment = 3,  // the machine cannot do it: no GL context, out of memory or disk, permissions
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

// "FILE: WHERE: WHAT", the shape of every bad-input message (WHERE may be empty).
[[noreturn]] void throw_bad_input(const std::filesystem::path& file, std::string_view where, std::string_view what);
[[noreturn]] void throw_environment(const std::filesystem::path& file, std::string_view what);

}  // namespace vxp
