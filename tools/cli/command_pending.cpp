// Subcommands whose issues have not landed. Each is registered with its real name and --help so that
// scripts can discover it, and refuses to run with a message naming the issue that brings it.
#include "command.h"
#include "vxp/formats/error.h"

namespace vxp::cli {

CLI::App* add_pending_command(CLI::App& app, const char* name, const char* description, const char* issue) {
  CLI::App* sub = app.add_subcommand(name, std::string(description) + " [not implemented yet: " + issue + "]");
  // Accept (and ignore) whatever arguments the finished command will take, so the message below is
  // what the user sees rather than a complaint about an argument (no fallthrough: the app would refuse them).
  sub->fallthrough(false);
  sub->allow_extras();
  sub->callback([name, issue] {
    throw Error(ErrorKind::usage, std::string("'vxp ") + name + "' is not implemented yet (" + issue + ")");
  });
  return sub;
}

void add_bench_command(CLI::App& app, const GlobalOptions&) {
  add_pending_command(app, "bench", "Measure run time against error", "issue 6");
}

}  // namespace vxp::cli
