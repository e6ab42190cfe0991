// The _granflow extension module: the library below apps/, so that a script runs the same code
// as the command line. granflow's two errors become Python's: InputError (exit 2) → ValueError,
// RunError (exit 1) → RuntimeError, each with the command line's message.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "granflow/core/error.hpp"
#include "granflow/core/memory_reuse.hpp"
#include "granflow/core/version.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_granflow, m) {
  m.doc() = "granflow: granular flows with DEM and SPH (compiled part of the granflow package)";
  granflow::reuse_freed_memory();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const granflow::InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const granflow::RunError& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });
  m.attr("__version__") = granflow::kVersion;
  m.attr("git_commit") = granflow::kGitCommit;
  m.attr("binary") = GRANFLOW_BINARY;          // the command line built beside this module
  m.attr("source_dir") = GRANFLOW_SOURCE_DIR;  // its source tree (cases/, examples/)
  granflow::python::bind_case(m);
  granflow::python::bind_simulation(m);
  granflow::python::bind_studies(m);
}
