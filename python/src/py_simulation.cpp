// granflow.Simulation: a RunSession (the run driver's own object) stepped from Python. The run
// writes its folder as `granflow run` does (frames, measures.csv, surface.csv, checkpoints,
// summary.json at finish), so a run from Python and one from the command line are the same
// files, bit for bit.
#include <fmt/format.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include "bindings.hpp"
#include "granflow/analysis/measures.hpp"
#include "granflow/cases/case_factory.hpp"
#include "granflow/io/atomic_file.hpp"
#include "granflow/io/vtk.hpp"
#include "granflow/run/case_loader.hpp"
#include "granflow/run/packing_cache.hpp"
#include "granflow/run/run_session.hpp"
#include "py_case.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;

namespace granflow::python {

namespace {

constexpr std::int64_t kNoLimit = std::numeric_limits<std::int64_t>::max();

py::object json_loads(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

/// An (n, components) float64 array (n for one component), copied from particle-major values.
py::array_t<double> array_of(const std::vector<double>& values, std::size_t n, int components) {
  std::vector<py::ssize_t> shape = {static_cast<py::ssize_t>(n)};
  if (components > 1) shape.push_back(components);
  py::array_t<double> a(shape);
  std::copy(values.begin(), values.end(), a.mutable_data());
  return a;
}

class PySimulation {
 public:
  PySimulation(const Config& cfg, RunOptions options) {
    py::gil_scoped_release nogil;  // a first DEM packing takes a while
    session_ = std::make_unique<RunSession>(cfg, options, console_);
  }

  static std::unique_ptr<PySimulation> create(const PyCase& c, const py::object& out, int threads) {
    RunOptions o;
    o.out_dir = out.is_none() ? fs::path(py::module_::import("tempfile")
                                             .attr("mkdtemp")(py::arg("prefix") = "granflow-run-")
                                             .cast<std::string>())
                              : fs::path(py::str(out).cast<std::string>());
    o.threads = threads;
    o.show_progress = false;
    o.cache_dir = packing_cache_dir({});
    return std::make_unique<PySimulation>(c.config(), o);
  }

  static std::unique_ptr<PySimulation> restart(const std::string& folder, int threads) {
    const fs::path dir(folder);
    if (!fs::exists(dir / "checkpoint.bin"))
      throw InputError(fmt::format("--restart {}: no checkpoint.bin in that folder", folder));
    RunOptions o;
    o.out_dir = dir;
    o.restart = true;
    o.threads = threads;
    o.show_progress = false;
    o.cache_dir = packing_cache_dir({});
    return std::make_unique<PySimulation>(load_case((dir / "case.toml").string(), {}), o);
  }

  /// Steps with the GIL released; between steps it takes the GIL for a moment to let Python
  /// see a signal (Ctrl-C: KeyboardInterrupt after the current step, with a checkpoint).
  void advance(double until, std::int64_t max_steps) {
    RunStatus status;
    {
      py::gil_scoped_release nogil;
      status = session_->advance(until, max_steps, [] {
        py::gil_scoped_acquire gil;
        return PyErr_CheckSignals() != 0;
      });
    }
    if (status == RunStatus::Interrupted) throw py::error_already_set();
  }

  void step(std::int64_t n) {
    if (n < 0) throw InputError(fmt::format("step: n = {}: must be >= 0", n));
    advance(std::numeric_limits<double>::infinity(), n);
  }

  void run(std::optional<double> until, std::optional<double> every, const py::object& callback) {
    const double end = until.value_or(session_->end_time());
    if (!every) {
      advance(end, kNoLimit);
      if (!callback.is_none()) callback(py::cast(this, py::return_value_policy::reference));
      return;
    }
    if (!(*every > 0.0)) throw InputError(fmt::format("run: every = {}: must be > 0", *every));
    // The callback times are multiples of `every` from the start, so that a restart calls it at
    // the same times as the run it continues.
    const double dt = session_->simulation().time_step();
    auto k = static_cast<std::int64_t>(std::floor(time() / *every + 0.5 * dt / *every)) + 1;
    while (time() < end - 0.5 * dt) {
      advance(std::min(end, static_cast<double>(k) * *every), kNoLimit);
      ++k;
      if (!callback.is_none()) callback(py::cast(this, py::return_value_policy::reference));
    }
  }

  double time() const { return session_->simulation().time(); }

  py::dict particles() const {
    const ParticleFrame f = session_->simulation().particles();
    const std::size_t n = f.size();
    const int d = f.dimension;
    py::dict out;
    py::array_t<double> pos({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(d)});
    auto p = pos.mutable_unchecked<2>();
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < d; ++k) p(i, k) = f.positions[i][k];
    out["positions"] = pos;
    out["extents"] = array_of(f.extents, n, 1);
    for (const auto& field : f.fields) {
      if (field.name == "id") {
        py::array_t<std::int64_t> ids(static_cast<py::ssize_t>(n));
        for (std::size_t i = 0; i < n; ++i)
          ids.mutable_data()[i] = static_cast<std::int64_t>(field.values[i]);
        out["ids"] = ids;
        continue;
      }
      // Vectors are stored with three components; a 2D run's come back with two (its spin, a
      // rotation about z, as one).
      if (field.components == 3 && d == 2) {
        const bool spin = field.name == "angular_velocity";
        const int keep = spin ? 1 : 2;
        std::vector<double> v(keep * n);
        for (std::size_t i = 0; i < n; ++i)
          for (int k = 0; k < keep; ++k) v[keep * i + k] = field.values[3 * i + (spin ? 2 : k)];
        out[py::str(field.name)] = array_of(v, n, keep);
      } else {
        out[py::str(field.name)] = array_of(field.values, n, field.components);
      }
    }
    return out;
  }

  py::object measures() const { return json_loads(session_->measures_json()); }

  /// Measures of the present state alone, from a measures object of its own (the run's
  /// accumulated ones are left alone).
  FrameMeasures present_measures() const {
    ParticleFrame f = session_->simulation().particles();
    f.time = time();
    return make_measures(session_->config())->at_frame(f);
  }

  std::string write_frame(const py::object& path) const {
    const fs::path p = path.is_none()
                           ? session_->out_dir() / fmt::format("snapshot_{:09d}.vtp", step_index())
                           : fs::path(py::str(path).cast<std::string>());
    ParticleFrame f = session_->simulation().particles();
    f.time = time();
    write_file_atomic(p, vtp_particles(f));
    return p.string();
  }

  std::string checkpoint(const py::object& path) {
    if (path.is_none()) {
      session_->outputs().write_checkpoint_now();
      return (session_->out_dir() / "checkpoint.bin").string();
    }
    const fs::path p(py::str(path).cast<std::string>());
    session_->outputs().write_checkpoint_to(p);
    return p.string();
  }

  py::object finish() {
    if (!session_->finished()) {
      py::gil_scoped_release nogil;
      summary_ = session_->finish();
    }
    return json_loads(summary_);
  }

  std::int64_t step_index() const { return session_->simulation().step_index(); }
  RunSession& session() { return *session_; }

 private:
  std::ostringstream console_;  // the driver's messages; the log.txt of the run keeps them
  std::unique_ptr<RunSession> session_;
  std::string summary_;
};

}  // namespace

void bind_simulation(py::module_& m) {
  py::class_<PySimulation>(m, "Simulation", R"(A run of a case, stepped from Python.

Simulation(case, out=None, threads=0) sets the run up in the folder `out` (a new
temporary folder if None) exactly as `granflow run` does: case.toml, log.txt, the
first output. Stepping writes the outputs at their times (frames, measures.csv,
surface.csv, checkpoints); finish() writes the last output, the checkpoint and
summary.json. The same case gives the same files, bit for bit, as `granflow run`.
Stepping releases the GIL; Ctrl-C raises KeyboardInterrupt after the current step,
with a checkpoint written, and Simulation.restart(out) continues from it.)")
      .def(py::init(&PySimulation::create), py::arg("case"), py::arg("out") = py::none(),
           py::arg("threads") = 0)
      .def_static("restart", &PySimulation::restart, py::arg("folder"), py::arg("threads") = 0,
                  "Continues the run in `folder` from its checkpoint.bin, as `granflow run "
                  "--restart folder` does.")
      .def("step", &PySimulation::step, py::arg("n") = 1, "Advances n time steps.")
      .def("run", &PySimulation::run, py::arg("until") = py::none(), py::arg("every") = py::none(),
           py::arg("callback") = py::none(),
           "Steps to the time `until` (default: case.end_time). With `every`, stops at each "
           "multiple of `every` (s of simulated time) and calls callback(sim) there, holding the "
           "GIL; without it, calls callback once at the end.")
      .def("finish", &PySimulation::finish,
           "Ends the run as `granflow run` does at the end time (the last output, the checkpoint, "
           "the measures' files, summary.json) and returns summary.json as a dict.")
      .def_property_readonly("time", &PySimulation::time, "Simulated time (s).")
      .def_property_readonly("step_index", &PySimulation::step_index)
      .def_property_readonly("time_step",
                             [](PySimulation& s) { return s.session().simulation().time_step(); })
      .def_property_readonly("end_time", [](PySimulation& s) { return s.session().end_time(); })
      .def_property_readonly("method",
                             [](PySimulation& s) { return s.session().simulation().method(); })
      .def_property_readonly("dimension",
                             [](PySimulation& s) { return s.session().simulation().dimension(); })
      .def_property_readonly(
          "particle_count",
          [](PySimulation& s) { return s.session().simulation().particle_count(); })
      .def_property_readonly(
          "out", [](PySimulation& s) { return s.session().out_dir().string(); }, "The run folder.")
      .def_property_readonly("particles", &PySimulation::particles,
                             R"(The particles now, as a dict of new numpy arrays (copies: they stay
valid and unchanged as the run goes on). positions (n, D); velocity (n, D);
extents (n,) (half-height above the centre: DEM radius, SPH Δy/2); ids (n,) int64;
DEM: angular_velocity (n,) in 2D (about z) or (n, 3), radius (n,);
SPH: density (n,), stress (n, 6) as xx, yy, zz, xy, yz, xz, and the method's other
fields. Rows are in the solver's order, which may change between steps (the DEM
reorders by cell): match rows by ids.)")
      .def("measures", &PySimulation::measures,
           "The run's measures over its outputs so far, as summary.json's \"measures\" will hold "
           "them (after finish(): equal to them).")
      .def(
          "frame_measures",
          [](const PySimulation& s) {
            py::dict d;
            for (const auto& q : s.present_measures().values) d[py::str(q.name)] = q.value;
            return d;
          },
          "The case's measures of the present state alone (run-out, height, area, ...).")
      .def(
          "free_surface",
          [](const PySimulation& s) {
            const Profile surface = s.present_measures().surface;
            return py::make_tuple(array_of(surface.x, surface.x.size(), 1),
                                  array_of(surface.y, surface.y.size(), 1));
          },
          "The free surface S(x) of the present state as (x, y) arrays (m), by the case's "
          "surface definition (docs/measures.md; the drum's in the drum frame).")
      .def(
          "diagnostics",
          [](PySimulation& s) {
            py::dict d;
            for (const auto& q : s.session().simulation().diagnostics())
              d[py::str(q.name)] = q.value;
            return d;
          },
          "Energies, contact counts and the like, as in log.txt.")
      .def("write_frame", &PySimulation::write_frame, py::arg("path") = py::none(),
           "Writes the particles now as a VTK .vtp file (default: snapshot_<step>.vtp in the run "
           "folder; the run's own frame series is not changed) and returns its path.")
      .def("checkpoint", &PySimulation::checkpoint, py::arg("path") = py::none(),
           "Writes the run folder's checkpoint.bin now (what restart reads), or with `path` the "
           "same checkpoint to that file (a snapshot: copied over the folder's checkpoint.bin, "
           "restart continues from it), and returns its path.");
}

}  // namespace granflow::python
