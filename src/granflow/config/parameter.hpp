#pragma once
// One row of the parameter table: the single source of parsing, validation and the generated
// config reference (docs/config.md).
#include <limits>
#include <string>
#include <vector>

namespace granflow {

enum class ParamType { Real, Integer, Boolean, String, RealList };

struct Parameter {
  std::string key;  // dotted TOML path, e.g. "dem.friction"
  ParamType type = ParamType::Real;
  std::string default_value;  // as a TOML literal: 0.4, "hertz", [0.0016, 0.003], true
  std::string unit;           // SI unit, "-" for dimensionless, "deg" for angles
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;  // true: min itself is not allowed
  bool max_open = false;
  std::vector<std::string> choices;  // allowed strings (String only; empty: any)
  std::string doc;                   // one line

  /// "in [0, 1)", "one of hertz, linear", ... for messages and the reference.
  std::string allowed() const;
};

using ParameterTable = std::vector<Parameter>;

/// Table-building helpers, so that area tables read as one line per key.
Parameter real_param(std::string key, double def, std::string unit, double min, double max,
                     std::string doc, bool min_open = false, bool max_open = false);
Parameter int_param(std::string key, long long def, long long min, long long max, std::string doc);
Parameter bool_param(std::string key, bool def, std::string doc);
Parameter string_param(std::string key, std::string def, std::vector<std::string> choices,
                       std::string doc);
Parameter list_param(std::string key, std::string def, std::string unit, double min, double max,
                     std::string doc, bool min_open = false);

const char* type_name(ParamType t);

}  // namespace granflow
