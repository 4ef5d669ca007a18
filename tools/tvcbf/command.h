#pragma once
// The pieces shared by every `tvcbf` subcommand.
//
// A subcommand lives in its own <name>_command.{h,cc} and exposes one
// function, `Command Add<Name>Command(CLI::App& app)`, which registers the
// subcommand and its options on `app` and returns the function that runs it.
// main.cc calls each Add...Command once and, after parsing, runs the one that
// was selected. Adding a subcommand is: write the pair of files, add the .cc
// to the tvcbf_cli target, add one line to main.cc.

#include <functional>
#include <string_view>

namespace CLI {
class App;
}  // namespace CLI

namespace tvcbf::tool {

/// Process exit codes used by every subcommand.
inline constexpr int kExitOk = 0;        ///< output written (per-item errors, if any, are in it)
inline constexpr int kExitFailure = 1;   ///< unexpected internal failure, or stdout could not be written
inline constexpr int kExitUsage = 2;     ///< bad command line or unusable top-level input

struct Command {
  CLI::App* app = nullptr;   ///< the registered subcommand (owned by the parent app)
  std::function<int()> run;  ///< runs it with the parsed options; returns the exit code
};

}  // namespace tvcbf::tool
