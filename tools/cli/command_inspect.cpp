// vxp inspect: show what a package holds, verify it, or extract a section.
#include <cstdio>
#include <iostream>

#include "command.h"
#include "tools/inspect/inspect.h"

namespace vxp::cli {

void add_inspect_command(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string file;
    bool verify = false;
    std::string extract;
    std::string output;
  };
  auto options = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("inspect", "Show what a .vxp package holds; verify it; extract a section");
  sub->add_option("file", options->file, "The package")->required();
  sub->add_flag("--verify", options->verify,
                "Check every checksum and cross-reference; exit 2 naming the first problem");
  auto* extract = sub->add_option("--extract", options->extract,
                                  "Write a section out: metadata (JSON), proxy (OBJ/PLY), points:LEVEL (PLY)");
  sub->add_option("-o,--output", options->output, "Where --extract writes")->needs(extract);
  extract->needs(sub->get_option("--output"));

  sub->callback([options, &global] {
    const PackageReader reader(options->file);
    if (!options->extract.empty()) {
      extract_section(reader, options->extract, options->output);
      if (global.json)
        std::cout << nlohmann::json{{"extracted", options->extract}, {"output", options->output}}.dump(2) << "\n";
      else if (!global.quiet)
        std::fprintf(stderr, "wrote %s to %s\n", options->extract.c_str(), options->output.c_str());
      return;
    }
    auto summary = inspect_package(reader);
    if (options->verify) summary["verified_checks"] = verify_package(reader);
    if (global.json) {
      std::cout << summary.dump(2) << "\n";
    } else {
      std::cout << format_inspection(summary);
      if (options->verify) std::cout << "\n  verified: " << summary["verified_checks"] << " checks, no problem\n";
    }
  });
}

}  // namespace vxp::cli
