#pragma once
// The pieces shared by every `tvcbf` subcommand.
//
// A subcommand lives in its own <name>_command.{h,cc} and exposes one
// function, `Command Add<Name>Command(CLI::App& app)`, which registers the
// subcommand and its options on `app` and returns the function that runs it.
// main.cc calls each Add...Command once and, after parsing, runs the one that
// was selected. Adding a subcommand is: write the pair of files, add the .cc
// to the tvcbf_tool library (tools/CMakeLists.txt), add one line to main.cc.

#include <charconv>
#include <cstdint>
#include <functional>
#include <optional>
#include <string_view>
#include <system_error>

namespace CLI {
class App;
}  // namespace CLI

namespace tvcbf::tool {

/// Process exit codes used by every subcommand.
inline constexpr int kExitOk = 0;        ///< output written (per-item errors, if any, are in it)
inline constexpr int kExitFailure = 1;   ///< unexpected internal failure, or stdout could not be written
inline constexpr int kExitUsage = 2;     ///< bad command line or unusable top-level input

/// A command-line count or seed: decimal digits only, within 2^64 - 1 (a
/// sign, spaces, a fraction or an out-of-range value are rejected, never
/// wrapped or clamped).
inline std::optional<std::uint64_t> ParseUnsigned(std::string_view s) {
  if (s.empty() || s.front() < '0' || s.front() > '9') return std::nullopt;
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

struct Command {
  CLI::App* app = nullptr;   ///< the registered subcommand (owned by the parent app)
  std::function<int()> run;  ///< runs it with the parsed options; returns the exit code
};

}  // namespace tvcbf::tool
