#pragma once
// `tvcbf scaling`: minimum scaling factors for pairs of shapes, JSON in, JSON
// out. The contract (input, output, errors, exit codes) is docs/cli.md.

#include <iosfwd>
#include <string>
#include <string_view>

#include "tvcbf/collision/scaling.h"
#include "tvcbf/command.h"

namespace tvcbf::tool {

struct ScalingCommandOptions {
  std::string input = "-";  ///< input file; "-" is stdin
  ScalingMethod method = ScalingSettings{}.method;
};

/// Registers the `scaling` subcommand on `app`.
Command AddScalingCommand(CLI::App& app);

/// Runs `tvcbf scaling` on an already-open input: reads one JSON document
/// from `in` (called `input_name` in messages, e.g. "stdin"), writes the
/// results to `out` and top-level errors to `err`. Returns the exit code
/// (kExitOk, kExitUsage or kExitFailure).
int RunScaling(std::istream& in, std::string_view input_name, std::ostream& out, std::ostream& err,
               ScalingMethod method);

/// Runs `tvcbf scaling` with the given options (opens options.input).
int RunScalingCommand(const ScalingCommandOptions& options, std::ostream& out, std::ostream& err);

}  // namespace tvcbf::tool
