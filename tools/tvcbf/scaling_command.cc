#include "tvcbf/scaling_command.h"

#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "tvcbf/io/shape_json.h"

namespace tvcbf::tool {

using namespace tvcbf::io;  // the tool reads and writes through the io module
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

constexpr std::string_view kName = "tvcbf scaling: ";
constexpr std::array<std::string_view, 2> kTopLevelKeys = {"tolerance", "pairs"};
constexpr std::array<std::string_view, 2> kPairKeys = {"a", "b"};

ordered_json ErrorResult(const std::string& message) {
  ordered_json r = ordered_json::object();
  r["status"] = "error";
  r["message"] = message;
  return r;
}

std::string SolverFailureMessage(const ScalingResult& r, const ScalingSettings& settings) {
  const std::string status(ScalingStatusName(r.status));
  switch (r.status) {
    case ScalingStatus::kMaxIterations:
      return "solver stopped at the iteration limit (" + std::to_string(settings.max_iterations) +
             ") before reaching the tolerance (solver status " + status + ")";
    case ScalingStatus::kNumericalError:
      return "solver failed with a numerical error after " + std::to_string(r.iterations) +
             " iterations (solver status " + status + ")";
    case ScalingStatus::kInvalidInput: return "solver rejected the input (solver status " + status + ")";
    case ScalingStatus::kSolved: break;
  }
  return "solver failed (solver status " + status + ")";
}

// One entry of "results" for the pair at `path`.
ordered_json SolvePair(const json& pair, const std::string& path, const ScalingSettings& settings) {
  RequireObject(pair, path);
  RequireKnownKeys(pair, path, kPairKeys);
  const Body a = ParseBody(RequireMember(pair, path, "a"), path + ".a");
  const Body b = ParseBody(RequireMember(pair, path, "b"), path + ".b");

  const ScalingResult r = ComputeScaling(a.shape, a.pose, b.shape, b.pose, settings);
  if (r.status != ScalingStatus::kSolved) {
    ordered_json e = ErrorResult(SolverFailureMessage(r, settings));
    e["solver_status"] = std::string(ScalingStatusName(r.status));
    return e;
  }
  // Never print NaN/Inf (nlohmann would write null): a non-finite "solved"
  // result is reported as an error.
  if (!std::isfinite(r.alpha) || !r.p_W.allFinite() || !r.grad_A.allFinite() || !r.grad_B.allFinite()) {
    ordered_json e = ErrorResult("solver returned a non-finite result (solver status " +
                                 std::string(ScalingStatusName(r.status)) + ")");
    e["solver_status"] = std::string(ScalingStatusName(r.status));
    return e;
  }
  ordered_json ok = ordered_json::object();
  ok["status"] = "ok";
  ok["alpha"] = r.alpha;
  ok["point"] = VectorToJson(r.p_W);
  ok["grad_a"] = VectorToJson(r.grad_A);
  ok["grad_b"] = VectorToJson(r.grad_B);
  ok["iterations"] = r.iterations;
  return ok;
}

// nlohmann messages start with "[json.exception.parse_error.101] ".
std::string_view WithoutExceptionId(std::string_view what) {
  if (what.starts_with("[json.exception.")) {
    if (const auto end = what.find("] "); end != std::string_view::npos) what.remove_prefix(end + 2);
  }
  return what;
}

}  // namespace

int RunScaling(std::istream& in, std::string_view input_name, std::ostream& out, std::ostream& err,
               ScalingMethod method) {
  std::string text;
  try {
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } catch (const std::exception& e) {  // e.g. libstdc++ filebuf on a directory
    err << kName << "cannot read " << input_name << ": " << e.what() << "\n";
    return kExitUsage;
  }
  if (in.bad()) {
    err << kName << "cannot read " << input_name << "\n";
    return kExitUsage;
  }
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, or out_of_range for numbers like 1e999
    err << kName << "invalid JSON input: " << WithoutExceptionId(e.what()) << "\n";
    return kExitUsage;
  }

  ScalingSettings settings;
  settings.method = method;
  const json* pairs = nullptr;
  try {
    RequireObject(doc, "");
    RequireKnownKeys(doc, "", kTopLevelKeys);
    const auto it = doc.find("pairs");
    if (it == doc.end()) {
      throw JsonInputError(R"(input has no "pairs" (expected {"pairs": [{"a": SHAPE, "b": SHAPE}, ...]}))");
    }
    if (!it->is_array()) throw JsonInputError("pairs must be an array of {\"a\": SHAPE, \"b\": SHAPE}, got " +
                                              DescribeJson(*it));
    pairs = &*it;
    if (const auto tol = doc.find("tolerance"); tol != doc.end()) {
      const double t = ParseNumber(*tol, "tolerance");
      if (!std::isfinite(t) || !(t > 0)) {
        throw JsonInputError("tolerance must be finite and > 0, got " + DescribeJson(*tol));
      }
      settings.tolerance = t;
    }
  } catch (const JsonInputError& e) {
    err << kName << e.what() << "\n";
    return kExitUsage;
  }

  ordered_json results = ordered_json::array();
  for (std::size_t i = 0; i < pairs->size(); ++i) {
    const std::string path = "pairs[" + std::to_string(i) + "]";
    try {
      results.push_back(SolvePair((*pairs)[i], path, settings));
    } catch (const JsonInputError& e) {
      results.push_back(ErrorResult(e.what()));
    }
  }
  ordered_json output = ordered_json::object();
  output["results"] = std::move(results);
  out << output.dump(-1, ' ', /*ensure_ascii=*/false, ordered_json::error_handler_t::replace) << "\n";
  out.flush();
  if (!out) {
    err << kName << "cannot write the output to stdout\n";
    return kExitFailure;
  }
  return kExitOk;
}

int RunScalingCommand(const ScalingCommandOptions& options, std::ostream& out, std::ostream& err) {
  if (options.input == "-") return RunScaling(std::cin, "stdin", out, err, options.method);
  std::ifstream file(options.input, std::ios::binary);
  if (!file.is_open()) {
    err << kName << "cannot open input file '" << options.input << "': " << std::strerror(errno) << "\n";
    return kExitUsage;
  }
  return RunScaling(file, "input file '" + options.input + "'", out, err, options.method);
}

Command AddScalingCommand(CLI::App& app) {
  struct State {
    ScalingCommandOptions options;
    std::string method = std::string(ScalingMethodName(ScalingSettings{}.method));
  };
  auto state = std::make_shared<State>();

  CLI::App* sub = app.add_subcommand(
      "scaling", "Minimum uniform scaling factor alpha* and its pose gradients for pairs of shapes "
                 "(JSON on stdin, JSON on stdout).");
  sub->add_option("-i,--input", state->options.input, "Read the input JSON from FILE instead of stdin ('-': stdin)")
      ->type_name("FILE");
  std::vector<std::string> method_names;
  for (const auto& e : NamesOf(ScalingMethod{})) method_names.emplace_back(e.name);
  sub->add_option("--method", state->method,
                  "Solver: the conic interior-point method or the support-function ray cast")
      ->check(CLI::IsMember(method_names))
      ->type_name("METHOD")
      ->capture_default_str();
  sub->footer(
      "Input:  {\"tolerance\": 1e-9 (optional), \"pairs\": [{\"a\": SHAPE, \"b\": SHAPE}, ...]}\n"
      "SHAPE:  {\"type\": ..., \"position\": [x, y, z], \"quaternion\": [w, x, y, z] (optional), parameters}\n"
      "Output: {\"results\": [{\"status\": \"ok\", \"alpha\", \"point\", \"grad_a\", \"grad_b\", \"iterations\"}\n"
      "         or {\"status\": \"error\", \"message\": ...}, one per pair]}\n"
      "Exit codes: 0 results written (check each status), 2 bad command line or top-level input, 1 other failure.\n"
      "Full description: docs/cli.md");

  return Command{sub, [state] {
                   // CLI::IsMember has checked the name.
                   state->options.method = EnumFromName<ScalingMethod>(state->method).value_or(state->options.method);
                   return RunScalingCommand(state->options, std::cout, std::cerr);
                 }};
}

}  // namespace tvcbf::tool
