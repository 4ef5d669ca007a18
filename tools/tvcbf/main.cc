// `tvcbf`: the command-line front end of the tvcbf library.
//
// Subcommands are registered below, one Add...Command call each (see
// command.h for how to add one). Exit codes: command.h and docs/cli.md.

#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "tvcbf/batch_command.h"
#include "tvcbf/command.h"
#include "tvcbf/run_command.h"
#include "tvcbf/scaling_command.h"
#include "tvcbf/sweep_command.h"
#include "tvcbf/view_command.h"

#ifndef TVCBF_VERSION
#define TVCBF_VERSION "0.1.0"
#endif

namespace {

using tvcbf::tool::Command;

std::string SubcommandList(const std::vector<Command>& commands) {
  std::string list;
  for (const Command& c : commands) list += (list.empty() ? "" : ", ") + c.app->get_name();
  return list;
}

int Main(int argc, char** argv) {
  CLI::App app{"tvcbf command-line tool", "tvcbf"};
  app.set_version_flag("--version", TVCBF_VERSION, "Print the version and exit");
  app.require_subcommand(1);

  std::vector<Command> commands;
  commands.push_back(tvcbf::tool::AddScalingCommand(app));
  commands.push_back(tvcbf::tool::AddRunCommand(app));
  commands.push_back(tvcbf::tool::AddViewCommand(app));
  commands.push_back(tvcbf::tool::AddBatchCommand(app));
  commands.push_back(tvcbf::tool::AddSweepCommand(app));
  // New subcommands are added here (command.h).

  app.footer("Run 'tvcbf SUBCOMMAND --help' for the options of a subcommand.");

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version
  } catch (const CLI::ParseError& e) {
    // Without a subcommand, CLI11 would only say "A subcommand is required";
    // name the offending first argument instead.
    if (app.get_subcommands().empty() && argc > 1) {
      const std::string first = argv[1];
      std::cerr << "tvcbf: " << (first.starts_with('-') ? "unknown option '" : "unknown subcommand '") << first
                << "' (subcommands: " << SubcommandList(commands)
                << ")\nRun 'tvcbf --help' for more information.\n";
    } else {
      app.exit(e);  // prints the message to stderr
    }
    return tvcbf::tool::kExitUsage;
  }
  for (const Command& c : commands) {
    if (c.app->parsed()) return c.run();
  }
  return tvcbf::tool::kExitUsage;  // unreachable: require_subcommand(1)
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Main(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "tvcbf: internal error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << "tvcbf: internal error\n";
  }
  return tvcbf::tool::kExitFailure;
}
