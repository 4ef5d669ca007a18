// libFuzzer target: the JSON query of `tvcbf scaling` (issue 7).
//
// The bytes are the input stream of tool::RunScaling (exactly what
// `tvcbf scaling` reads from stdin); the output goes to string streams. Any
// exit code is fine. Findings: crashes, sanitizer reports, exceptions escaping
// RunScaling, and breaches of the output contract of docs/cli.md:
//   * exit 0: stdout is one JSON document {"results": [...]}, one result per
//     pair, each {"status": "ok", alpha, point [3], grad_a [6], grad_b [6],
//     iterations} with finite numbers (NaN/inf would be printed as null) or
//     {"status": "error", "message": ...};
//   * exit 2 (input that stops the run): nothing on stdout, a message on stderr
//     starting with "tvcbf scaling: ".
// The solver is chosen by the parity of the input length (odd: interior
// point, even: the default ray cast with its fallback), so every input stays
// a valid `tvcbf scaling` input and a trailing space flips the method.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tvcbf/command.h"
#include "tvcbf/scaling_command.h"

namespace {

using nlohmann::json;

[[noreturn]] void Finding(const std::string& what, const std::string& out, const std::string& err) {
  std::fprintf(stderr, "fuzz_scaling_query: %s\n--- stdout:\n%s\n--- stderr:\n%s\n", what.c_str(),
               out.substr(0, 2000).c_str(), err.substr(0, 2000).c_str());
  std::abort();
}

bool FiniteNumbers(const json& j, std::size_t n) {
  if (!j.is_array() || j.size() != n) return false;
  for (const json& e : j) {
    if (!e.is_number() || !std::isfinite(e.get<double>())) return false;
  }
  return true;
}

// The number of pairs of the input when it is an object with an array "pairs".
long PairCount(const std::string& text) {
  const json doc = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!doc.is_object()) return -1;
  const auto it = doc.find("pairs");
  return it != doc.end() && it->is_array() ? static_cast<long>(it->size()) : -1;
}

void CheckOk(const std::string& text, const std::string& out, const std::string& err) {
  const json doc = json::parse(out, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) Finding("exit 0 but stdout is not JSON", out, err);
  if (!doc.is_object() || doc.size() != 1 || !doc.contains("results") || !doc["results"].is_array()) {
    Finding("exit 0 but stdout is not {\"results\": [...]}", out, err);
  }
  const json& results = doc["results"];
  if (static_cast<long>(results.size()) != PairCount(text)) Finding("one result per pair expected", out, err);
  for (const json& r : results) {
    if (!r.is_object() || !r.contains("status") || !r["status"].is_string()) Finding("result without a status", out, err);
    const std::string status = r["status"].get<std::string>();
    if (status == "ok") {
      if (!r.contains("alpha") || !r["alpha"].is_number() || !std::isfinite(r["alpha"].get<double>()) ||
          !(r["alpha"].get<double>() >= 0)) {
        Finding("ok result with a missing, non-finite or negative alpha", out, err);
      }
      if (!r.contains("point") || !FiniteNumbers(r["point"], 3) || !r.contains("grad_a") ||
          !FiniteNumbers(r["grad_a"], 6) || !r.contains("grad_b") || !FiniteNumbers(r["grad_b"], 6) ||
          !r.contains("iterations") || !r["iterations"].is_number_integer()) {
        Finding("ok result with a missing or non-finite field", out, err);
      }
    } else if (status == "error") {
      if (!r.contains("message") || !r["message"].is_string() || r["message"].get<std::string>().empty()) {
        Finding("error result without a message", out, err);
      }
    } else {
      Finding("unknown result status", out, err);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const tvcbf::ScalingMethod method =
      size % 2 == 1 ? tvcbf::ScalingMethod::kInteriorPoint : tvcbf::ScalingMethod::kSupportRaycast;
  std::istringstream in(text);
  std::ostringstream out, err;
  int rc = 0;
  try {
    rc = tvcbf::tool::RunScaling(in, "fuzz", out, err, method);
  } catch (const std::exception& e) {
    Finding(std::string("exception escaped RunScaling: ") + e.what(), out.str(), err.str());
  } catch (...) {
    Finding("non-std exception escaped RunScaling", out.str(), err.str());
  }
  if (rc == tvcbf::tool::kExitOk) {
    CheckOk(text, out.str(), err.str());
  } else if (rc == tvcbf::tool::kExitUsage) {
    if (!out.str().empty()) Finding("exit 2 with output on stdout", out.str(), err.str());
    if (err.str().rfind("tvcbf scaling: ", 0) != 0) Finding("exit 2 without a message on stderr", out.str(), err.str());
  } else {
    Finding("unexpected exit code " + std::to_string(rc), out.str(), err.str());
  }
  return 0;
}
