// The compiled part of the tvcbf Python package (tvcbf._tvcbf); the package's
// __init__.py re-exports it. Docs: python/tvcbf/__init__.py.

#include <stdexcept>

#include "common.h"
#include "tvcbf/io/errors.h"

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

  // std::invalid_argument -> ValueError is pybind11's default translation.
  // tvcbf::InputError, the base of every input error of the library (a
  // parameter, a JSON/YAML field, a URDF, a mesh, ...), is tvcbf.InputError,
  // a ValueError subclass; the io errors with their own Python class are its
  // subclasses, the others (JsonInputError, UrdfError, MeshError) raise
  // tvcbf.InputError itself. pybind11 tries the translators registered last
  // first, so the base is registered before the derived classes.
  auto& input_error = py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  input_error.doc() =
      "Invalid input (a ValueError): a parameter, a JSON/YAML field, a URDF, a mesh file, ...; the message "
      "names the file (where there is one), the field and the value. Base of ScenarioError and RobotFileError.";
  py::register_exception<io::ScenarioError>(m, "ScenarioError", input_error).doc() =
      "A problem with a scenario file or an override (an InputError); the message names the file and field.";
  py::register_exception<io::RobotFileError>(m, "RobotFileError", input_error).doc() =
      "A problem with a robot file or its URDF (an InputError); the message names the file and field.";

  python::BindGeometry(m);
  python::BindFilter(m);
  python::BindEstimation(m);
  python::BindKinematics(m);
  python::BindScenario(m);
  python::BindRobotIo(m);
}
