// The compiled part of the tvcbf Python package (tvcbf._tvcbf); the package's
// __init__.py re-exports it. Docs: python/tvcbf/__init__.py.

#include <stdexcept>

#include "common.h"
#include "tvcbf/io/robot_file.h"
#include "tvcbf/io/scenario_file.h"
#include "tvcbf/io/shape_json.h"

#ifndef TVCBF_VERSION
#define TVCBF_VERSION "unknown"
#endif

PYBIND11_MODULE(_tvcbf, m) {
  namespace py = pybind11;
  using namespace tvcbf;
  m.doc() =
      "tvcbf: time-varying control barrier functions from differentiable optimisation "
      "(compiled bindings; import the package `tvcbf`, not this module).";
  m.attr("__version__") = TVCBF_VERSION;

  // std::invalid_argument -> ValueError is pybind11's default translation;
  // the tool layer's input errors become ValueError subclasses.
  py::register_exception<io::ScenarioError>(m, "ScenarioError", PyExc_ValueError).doc() =
      "A problem with a scenario file or an override (a ValueError); the message names the file and field.";
  py::register_exception<io::RobotFileError>(m, "RobotFileError", PyExc_ValueError).doc() =
      "A problem with a robot file or its URDF (a ValueError); the message names the file and field.";
  py::register_exception<io::JsonInputError>(m, "InputError", PyExc_ValueError).doc() =
      "An invalid field of a JSON/YAML document (a ValueError); the message names the field.";

  python::BindGeometry(m);
  python::BindFilter(m);
  python::BindEstimation(m);
  python::BindKinematics(m);
  python::BindScenario(m);
}
