// granflow.run and granflow.paper_numbers: the command line's run driver and the paper's
// numbers, called in-process.
#include <fmt/format.h>

#include <csignal>
#include <fstream>
#include <sstream>

#include "bindings.hpp"
#include "granflow/core/interrupt.hpp"
#include "granflow/run/packing_cache.hpp"
#include "granflow/run/run_driver.hpp"
#include "granflow/study/paper_numbers.hpp"
#include "py_case.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;

namespace granflow::python {

namespace {

py::object json_loads(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

/// The run driver installs granflow's SIGINT/SIGTERM handlers (a flag it polls between steps);
/// Python's own are put back afterwards.
class SavedSignalActions {
 public:
  SavedSignalActions() {
    sigaction(SIGINT, nullptr, &int_);
    sigaction(SIGTERM, nullptr, &term_);
  }
  ~SavedSignalActions() {
    sigaction(SIGINT, &int_, nullptr);
    sigaction(SIGTERM, &term_, nullptr);
  }
  SavedSignalActions(const SavedSignalActions&) = delete;
  SavedSignalActions& operator=(const SavedSignalActions&) = delete;

 private:
  struct sigaction int_ {};
  struct sigaction term_ {};
};

py::object run(const PyCase& c, const std::string& out, int threads) {
  RunOptions o;
  o.out_dir = out;
  o.threads = threads;
  o.show_progress = false;
  o.cache_dir = packing_cache_dir({});
  std::ostringstream console;
  RunResult r;
  int signal = 0;
  {
    py::gil_scoped_release nogil;
    SavedSignalActions saved;
    clear_interrupt();
    r = run_case(c.config(), o, console);
    signal = interrupt_signal();
    clear_interrupt();
  }
  if (r.status == RunStatus::Interrupted) {
    if (signal == SIGINT) {
      PyErr_SetInterrupt();
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
    throw RunError(
        fmt::format("the run was interrupted at t = {:.6g} s; resume it with "
                    "granflow.Simulation.restart({})",
                    r.time, out));
  }
  std::ifstream in(fs::path(out) / "summary.json");
  std::stringstream text;
  text << in.rdbuf();
  return json_loads(text.str());
}

}  // namespace

void bind_studies(py::module_& m) {
  m.def("run", &run, py::arg("case"), py::arg("out"), py::arg("threads") = 0,
        "Runs the case to its end time into the run folder `out` with the command line's driver "
        "(`granflow run`), the GIL released, and returns its summary.json as a dict. Ctrl-C "
        "stops it with a checkpoint and raises KeyboardInterrupt.");
  m.def(
      "paper_numbers", [] { return json_loads(paper_numbers_json()); },
      "The paper's published numbers, as `granflow paper-numbers` prints them: {\"entries\": "
      "[...], \"fixed\": [...], \"experiment\": {case: [...]}}.");
}

}  // namespace granflow::python
