// libFuzzer target: the scenario loader (issue 7).
//
//   bytes -> YAML text -> io::ParseYamlText -> io::ParseScenario -> sim::Validate
//
// The loader's documented failures are io::ScenarioError (YAML syntax,
// nesting, duplicate keys), io::JsonInputError (a bad field) and
// std::invalid_argument (sim::Validate, library validation). They are
// caught and ignored; any other exception, a crash or a sanitizer report is
// a finding. The simulation is not run.
//
// An arm scenario names a robot file (`robot.model`, relative to
// scenarios/ as for the shipped files), which the loader reads. Inputs that
// name a file outside the repository's models/ (or
// tests/malformed/scenarios/models/) directory are skipped, so
// the fuzzer cannot make the loader read /dev/zero, /proc/... or files of
// the machine (reading an arbitrary named file is what a CLI does when told
// to; it is not a parser bug).

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <typeinfo>

#include <cxxabi.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include "tvcbf/io/scenario_file.h"
#include "tvcbf/io/shape_json.h"
#include "tvcbf/sim/scenario.h"

namespace {

const std::string kScenarioDir = TVCBF_SOURCE_DIR "/scenarios";

[[noreturn]] void Finding(const char* what, const std::exception* e) {
  std::string type = "?";
  if (e) {
    int status = 0;
    char* name = abi::__cxa_demangle(typeid(*e).name(), nullptr, nullptr, &status);
    type = status == 0 && name ? name : typeid(*e).name();
    std::free(name);
  }
  std::fprintf(stderr, "fuzz_scenario_loader: %s (%s): %s\n", what, type.c_str(), e ? e->what() : "");
  std::abort();
}

bool Inside(const std::filesystem::path& p, const std::filesystem::path& dir) {
  const std::filesystem::path rel = p.lexically_relative(dir);
  return !rel.empty() && *rel.begin() != "..";
}

// True if robot.model (when present) resolves, as ParseScenario resolves it,
// to a path inside models/ or the malformed corpus' robot files.
bool ModelInsideRepository(const nlohmann::json& doc) {
  static const std::filesystem::path kModels = std::filesystem::weakly_canonical(TVCBF_SOURCE_DIR "/models");
  static const std::filesystem::path kMalformedModels =
      std::filesystem::weakly_canonical(TVCBF_SOURCE_DIR "/tests/malformed/scenarios/models");
  if (!doc.is_object()) return true;
  const auto robot = doc.find("robot");
  if (robot == doc.end() || !robot->is_object()) return true;
  const auto model = robot->find("model");
  if (model == robot->end() || !model->is_string()) return true;
  std::string file = model->get<std::string>();
  if (file.empty()) return true;
  if (file.front() != '/') file = kScenarioDir + "/" + file;
  file = file.substr(0, file.find('\0'));  // what open() sees
  std::error_code ec;
  const std::filesystem::path canonical = std::filesystem::weakly_canonical(file, ec);
  return !ec && (Inside(canonical, kModels) || Inside(canonical, kMalformedModels));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json doc = tvcbf::io::ParseYamlText(text, "fuzz");
    if (!ModelInsideRepository(doc)) return -1;
    const tvcbf::sim::Scenario scenario = tvcbf::io::ParseScenario(doc, kScenarioDir);
    tvcbf::sim::Validate(scenario);
  } catch (const tvcbf::io::ScenarioError&) {
  } catch (const tvcbf::io::JsonInputError&) {
  } catch (const std::invalid_argument&) {
  } catch (const std::exception& e) {
    Finding("unexpected exception", &e);
  } catch (...) {
    Finding("unexpected non-std exception", nullptr);
  }
  return 0;
}
