#pragma once
// granflow.Case: a validated case configuration, from a case file or a dict, with overrides
// applied as `--set` applies them, so that a bad key or value fails with the same message.
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "granflow/config/config.hpp"

namespace granflow::python {

class PyCase {
 public:
  /// A case file with overrides ("key=value", as --set).
  PyCase(std::string path, std::vector<std::string> overrides);

  /// Sets `key` (dotted) to a Python value and validates the case again; on an error the case
  /// keeps its old value.
  void set(const std::string& key, const pybind11::handle& value);
  pybind11::object get(const std::string& key) const;

  const Config& config() const { return cfg_; }
  const std::string& path() const { return path_; }
  const std::vector<std::string>& overrides() const { return overrides_; }

 private:
  void reload();

  std::string path_;  // the case file; empty: a case from defaults and overrides (a dict)
  std::vector<std::string> overrides_;
  Config cfg_;
};

/// `key=value` as --set takes it, from a Python value (bool, int, float, str, list of numbers).
std::string override_text(const std::string& key, const pybind11::handle& value);

}  // namespace granflow::python
