// Scenario files and the simulation runner (src/tvcbf/io/scenario_file.h,
// tvcbf/sim/planar_sim.h, tvcbf/sim/arm_sim.h; summary as tools/tvcbf/run_command.cc).

#include <algorithm>
#include <stdexcept>

#include "common.h"
#include "tvcbf/io/run_output.h"
#include "tvcbf/io/scenario_file.h"
#include "tvcbf/sim/arm_sim.h"
#include "tvcbf/sim/motion.h"
#include "tvcbf/sim/run.h"
#include "tvcbf/common/check.h"

namespace tvcbf::python {
namespace {

/// A loaded scenario with the tree it was parsed from (overrides applied).
struct PyScenario {
  std::string file;
  sim::Scenario scenario;
  nlohmann::json resolved;
};

/// A run: the log as arrays plus the summary.
struct PyRunResult {
  std::vector<std::string> columns;
  py::array_t<double> data;
  std::vector<std::string> qp_status, status;
  py::object summary;

  py::array_t<double> Column(const std::string& name) const {
    for (size_t c = 0; c < columns.size(); ++c) {
      if (columns[c] == name) {
        const py::ssize_t rows = data.shape(0);
        py::array_t<double> col(rows);
        auto out = col.mutable_unchecked<1>();
        auto in = data.unchecked<2>();
        for (py::ssize_t r = 0; r < rows; ++r) out(r) = in(r, static_cast<py::ssize_t>(c));
        return col;
      }
    }
    throw py::key_error("no column \"" + name + "\" in the log");
  }
};

}  // namespace

void BindScenario(py::module_& m) {
  py::class_<PyScenario> sc(m, "Scenario", R"doc(
A validated scenario (docs/scenarios.md), as loaded by load_scenario. Read-only;
change it with overrides (load_scenario(file, ["controller.k=2"])).
)doc");
  sc.def_readonly("file", &PyScenario::file, "The scenario file.");
  // Plain fields of the scenario, read-only.
  const auto field = [&sc](const char* name, auto member, const char* doc) {
    sc.def_property_readonly(name, [member](const PyScenario& s) { return s.scenario.*member; }, doc);
  };
  field("name", &sim::Scenario::name, "name.");
  field("description", &sim::Scenario::description, "description.");
  field("dt", &sim::Scenario::dt, "Control period (s).");
  field("duration", &sim::Scenario::duration, "Duration (s).");
  field("plant_substeps", &sim::Scenario::plant_substeps, "Plant steps per period.");
  field("seed", &sim::Scenario::seed, "Seed of the sensor noise.");
  sc.def_property_readonly(
      "robot_type", [](const PyScenario& s) { return std::string(tvcbf::EnumName(s.scenario.robot_type)); },
      "\"planar\" or \"arm\".");
  sc.def_property_readonly(
      "plant", [](const PyScenario& s) { return std::string(tvcbf::EnumName(s.scenario.plant)); }, "\"kinematic\" or \"mujoco\".");
  sc.def_property_readonly(
      "controller", [](const PyScenario& s) { return sim::ControllerName(s.scenario.controller); },
      "\"tvcbf\", \"static_cbf\", \"circular_cbf\", \"mpc\" or \"none\".");
  sc.def_property_readonly(
      "obstacle_names",
      [](const PyScenario& s) {
        std::vector<std::string> n;
        for (const auto& o : s.scenario.obstacles) n.push_back(o.name);
        return n;
      },
      "Obstacle names.");
  sc.def_property_readonly(
      "obstacle_static",
      [](const PyScenario& s) {
        std::vector<bool> f;
        for (const auto& o : s.scenario.obstacles) f.push_back(sim::IsStatic(o.motion));
        return f;
      },
      "Per obstacle: True when its motion never moves it (type static, or no velocity, one waypoint, no "
      "amplitude; no angular velocity): geometry.json's \"static\".");
  sc.def_property_readonly(
      "pair_names", [](const PyScenario& s) { return sim::PairNames(s.scenario); },
      "Ground-truth pair names r{i}_o{j}_p{l}, in log column order.");
  sc.def_property_readonly(
      "robot_shapes", [](const PyScenario& s) { return sim::RobotShapes(s.scenario); },
      "The robot's collision primitives (list[Shape]).");
  sc.def_property_readonly(
      "robot_model",
      [](const PyScenario& s) -> std::optional<RobotModel> {
        if (s.scenario.robot_type != sim::RobotType::kArm || !s.scenario.arm.model) return std::nullopt;
        return *s.scenario.arm.model;
      },
      "Arm scenarios: the RobotModel (a copy); planar: None.");
  sc.def_property_readonly(
      "self_collision_pairs",
      [](const PyScenario& s) {
        std::vector<std::pair<int, int>> pairs;
        if (s.scenario.robot_type != sim::RobotType::kArm) return pairs;
        for (const SelfCollisionPair& p : sim::SelfCollisionPairs(s.scenario.arm)) pairs.emplace_back(p.a, p.b);
        return pairs;
      },
      "Arm scenarios: the self-collision pairs (a, b) of the filter (empty with arm.self_collision: false); "
      "planar: [].");
  sc.def_property_readonly(
      "resolved", [](const PyScenario& s) { return JsonToPython(s.resolved); },
      "The scenario tree as run (YAML as a dict, overrides applied).");
  sc.def(
      "with_seed",
      [](const PyScenario& s, std::uint64_t seed) {
        PyScenario c = s;
        c.scenario.seed = seed;
        if (c.resolved.is_object()) c.resolved["seed"] = seed;
        return c;
      },
      py::arg("seed"),
      "A copy with another seed of the sensor noise: the same run as load_scenario(file, overrides + "
      "['seed=<seed>']) without parsing the file again (what tvcbf sweep does per run).");
  sc.def("__repr__", [](const PyScenario& s) {
    return "<Scenario " + s.scenario.name + " (" + sim::ControllerName(s.scenario.controller) + ") from " + s.file +
           ">";
  });

  m.def(
      "load_scenario",
      [](const std::string& file, const std::vector<std::string>& overrides) {
        PyScenario s;
        s.file = file;
        s.scenario = io::LoadScenario(file, overrides, &s.resolved);
        return s;
      },
      py::arg("file"), py::arg("overrides") = std::vector<std::string>{}, R"doc(
Reads and validates a scenario file (YAML, docs/scenarios.md). overrides are
`tvcbf run --set` assignments "path=value" (YAML value), e.g.
["controller.k=2", "seed=3", "obstacles.0.motion.velocity=[-6, 0, 0]"].
Problems raise ScenarioError (a ValueError) naming the file and the field.
)doc");

  py::class_<PyRunResult> rr(m, "RunResult", R"doc(
The outcome of run_scenario: the per-tick log (columns, data as a
(rows, len(columns)) array, qp_status and status per tick; columns as log.csv,
docs/scenarios.md "Outputs") and summary, a dict with the fields of
summary.json (non-finite numbers as None).
)doc");
  rr.def_readonly("columns", &PyRunResult::columns, "Numeric column names (list[str]).");
  rr.def_readonly("data", &PyRunResult::data, "The numeric log, (rows, len(columns)) float64.");
  rr.def_readonly("qp_status", &PyRunResult::qp_status, "Per tick: the controller's QP status.");
  rr.def_readonly("status", &PyRunResult::status, "Per tick: the controller's status.");
  rr.def_readonly("summary", &PyRunResult::summary, "summary.json as a dict.");
  rr.def_property_readonly(
      "rows", [](const PyRunResult& r) { return r.data.shape(0); }, "Number of ticks.");
  rr.def("column", &PyRunResult::Column, py::arg("name"), "One column as a (rows,) array; KeyError if absent.");
  rr.def("__getitem__", &PyRunResult::Column, py::arg("name"), "result[name]: the same as column(name).");
  rr.def(
      "__contains__",
      [](const PyRunResult& r, const std::string& name) {
        return std::find(r.columns.begin(), r.columns.end(), name) != r.columns.end();
      },
      py::arg("name"));

  m.def(
      "run_scenario",
      [](const PyScenario& s) {
        sim::RunResult result;
        {
          py::gil_scoped_release release;
          try {
            result = sim::RunScenario(s.scenario);
          } catch (const std::invalid_argument& e) {
            throw InputError(s.file + ": " + e.what());
          }
        }
        PyRunResult out;
        const sim::RunLog& log = result.log;
        out.columns = log.columns;
        const py::ssize_t rows = log.rows(), cols = static_cast<py::ssize_t>(log.columns.size());
        out.data = py::array_t<double>({rows, cols});
        if (rows * cols > 0) std::copy(log.data.begin(), log.data.begin() + rows * cols, out.data.mutable_data());
        out.qp_status = log.qp_status;
        out.status = log.status;
        out.summary = JsonToPython(io::SummaryToJson(result.summary, s.scenario.description));
        return out;
      },
      py::arg("scenario"), R"doc(
Runs a scenario (the simulation of `tvcbf run`, without writing files) and
returns a RunResult. The GIL is released while it runs.
)doc");
  m.def(
      "run_summary",
      [](const PyScenario& s) {
        sim::RunResult result;
        {
          py::gil_scoped_release release;
          try {
            result = sim::RunScenario(s.scenario);
          } catch (const std::invalid_argument& e) {
            throw InputError(s.file + ": " + e.what());
          }
        }
        return JsonToPython(io::SummaryToJson(result.summary, s.scenario.description));
      },
      py::arg("scenario"), R"doc(
Runs a scenario as run_scenario does and returns only its summary (the dict
of summary.json), without converting the log: what sweeps need per run.
)doc");
}

}  // namespace tvcbf::python
