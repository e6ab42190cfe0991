#include "py_case.hpp"

#include <fmt/format.h>
#include <pybind11/stl.h>

#include <utility>

#include "bindings.hpp"
#include "granflow/cases/parameter_table.hpp"
#include "granflow/run/case_check.hpp"
#include "granflow/run/case_loader.hpp"
#include "granflow/run/packing_cache.hpp"

namespace py = pybind11;

namespace granflow::python {

namespace {

/// A TOML basic string.
std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

/// A number as TOML: Python's repr of a float is its shortest round-trip text, so the case
/// holds the same double as `--set key=<that text>`.
std::string toml_number(const py::handle& v) {
  if (py::isinstance<py::bool_>(v))
    throw InputError(
        fmt::format("expected a number, got {}", py::str(py::repr(v)).cast<std::string>()));
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  const py::object f = py::module_::import("builtins").attr("float")(v);
  return py::repr(f).cast<std::string>();
}

std::string toml_literal(const std::string& key, const py::handle& v) {
  try {
    if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
    if (py::isinstance<py::str>(v)) return toml_string(v.cast<std::string>());
    if (py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v)) return toml_number(v);
    if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v) || py::hasattr(v, "tolist")) {
      py::object seq =
          py::hasattr(v, "tolist") ? v.attr("tolist")() : py::reinterpret_borrow<py::object>(v);
      std::string out = "[";
      for (const auto& item : seq) out += (out.size() > 1 ? ", " : "") + toml_number(item);
      return out + "]";
    }
    return toml_number(v);  // numpy scalars and other numbers
  } catch (const py::error_already_set&) {
    throw InputError(fmt::format("{} = {}: not a number, string, boolean or list of numbers", key,
                                 py::str(py::repr(v)).cast<std::string>()));
  } catch (const py::cast_error&) {
    throw InputError(fmt::format("{} = {}: not a number, string, boolean or list of numbers", key,
                                 py::str(py::repr(v)).cast<std::string>()));
  }
}

/// {"dem": {"friction": 0.4}} and {"dem.friction": 0.4} alike, as dotted keys.
void flatten(const py::dict& d, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& [k, v] : d) {
    const std::string key = prefix + py::str(k).cast<std::string>();
    if (py::isinstance<py::dict>(v))
      flatten(py::reinterpret_borrow<py::dict>(v), key + ".", out);
    else
      out.push_back(override_text(key, v));
  }
}

std::vector<std::string> overrides_of(const py::object& o) {
  std::vector<std::string> out;
  if (o.is_none()) return out;
  if (py::isinstance<py::dict>(o)) {
    flatten(py::reinterpret_borrow<py::dict>(o), "", out);
    return out;
  }
  return o.cast<std::vector<std::string>>();  // ["key=value", ...] as --set
}

py::dict check_dict(const PyCase& c) {
  const CaseCheck k = check_case(
      c.config(), packing_cache_dir(std::filesystem::path("runs") / ".packing-cache").string());
  py::dict d;
  d["particles"] = k.particles;
  d["time_step"] = k.time_step;
  d["end_time"] = k.end_time;
  d["steps"] = k.steps;
  d["output_interval"] = k.output_interval;
  for (const auto& q : k.derived) d[py::str(q.name)] = q.value;
  return d;
}

}  // namespace

std::string override_text(const std::string& key, const py::handle& value) {
  return key + "=" + toml_literal(key, value);
}

PyCase::PyCase(std::string path, std::vector<std::string> overrides)
    : path_(std::move(path)), overrides_(std::move(overrides)) {
  reload();
}

void PyCase::reload() {
  cfg_ = path_.empty() ? Config::load_string("", "<dict>", all_parameters(), overrides_)
                       : load_case(path_, overrides_);
}

void PyCase::set(const std::string& key, const py::handle& value) {
  auto old = overrides_;
  overrides_.push_back(override_text(key, value));
  try {
    reload();
  } catch (...) {
    overrides_ = std::move(old);
    throw;
  }
}

py::object PyCase::get(const std::string& key) const {
  for (const auto& p : cfg_.table()) {
    if (p.key != key) continue;
    switch (p.type) {
      case ParamType::Real:
        return py::float_(cfg_.real(key));
      case ParamType::Integer:
        return py::int_(cfg_.integer(key));
      case ParamType::Boolean:
        return py::bool_(cfg_.boolean(key));
      case ParamType::String:
        return py::str(cfg_.string(key));
      case ParamType::RealList:
        return py::cast(cfg_.reals(key));
    }
  }
  throw py::key_error(fmt::format("unknown key '{}'", key));
}

void bind_case(py::module_& m) {
  py::class_<PyCase>(m, "Case",
                     R"(A validated granflow case: every key of the parameter table has a value.

Case(values) builds one from the defaults and a dict of values, nested
({"case": {"method": "sph"}}) or dotted ({"case.method": "sph"}).
Case.from_toml(path, overrides) reads a case file. Bad keys and values raise
ValueError with the command line's message (key, value, what is allowed).)")
      .def(py::init([](const py::object& values) { return PyCase("", overrides_of(values)); }),
           py::arg("values") = py::none())
      .def_static(
          "from_toml",
          [](const std::string& path, const py::object& overrides) {
            return PyCase(path, overrides_of(overrides));
          },
          py::arg("path"), py::arg("overrides") = py::none(),
          "Reads a case file; overrides: a dict of key -> value, or a list of 'key=value' as "
          "--set takes them.")
      .def("set", &PyCase::set, py::arg("key"), py::arg("value"),
           "Sets a key and validates the case (ValueError naming the key if not allowed).")
      .def("get", &PyCase::get, py::arg("key"))
      .def("__getitem__", &PyCase::get)
      .def("__setitem__", &PyCase::set)
      .def("keys",
           [](const PyCase& c) {
             std::vector<std::string> keys;
             for (const auto& p : c.config().table()) keys.push_back(p.key);
             return keys;
           })
      .def("to_dict",
           [](const PyCase& c) {
             py::dict d;
             for (const auto& p : c.config().table()) d[py::str(p.key)] = c.get(p.key);
             return d;
           })
      .def(
          "to_toml", [](const PyCase& c) { return c.config().to_toml(); },
          "The resolved case as TOML (what a run folder's case.toml holds).")
      .def(
          "where", [](const PyCase& c, const std::string& key) { return c.config().where(key); },
          "Where a key's value came from: file:line, --set or default.")
      .def("check", &check_dict,
           "Builds the simulation (a DEM bed is packed once into the cache) and returns what "
           "`granflow check` prints: particles, time_step, end_time, steps, output_interval and "
           "the method's derived quantities.")
      .def_property_readonly("path", &PyCase::path)
      .def_property_readonly("overrides", &PyCase::overrides)
      .def("__repr__", [](const PyCase& c) {
        return fmt::format("<granflow.Case {} {} {}D from {}>", c.config().string("case.type"),
                           c.config().string("case.method"), c.config().integer("case.dimension"),
                           c.path().empty() ? "a dict" : c.path());
      });
}

}  // namespace granflow::python
