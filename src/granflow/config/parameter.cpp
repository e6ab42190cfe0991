#include "granflow/config/parameter.hpp"

#include <fmt/format.h>

#include <cmath>

namespace granflow {

namespace {
std::string number(double v) {
  return fmt::format("{}", v);
}
}  // namespace

std::string Parameter::allowed() const {
  switch (type) {
    case ParamType::Boolean:
      return "true or false";
    case ParamType::String: {
      if (choices.empty()) return "any string";
      std::string s = "one of ";
      for (std::size_t i = 0; i < choices.size(); ++i) s += (i ? ", " : "") + choices[i];
      return s;
    }
    default:
      break;
  }
  const bool has_min = std::isfinite(min), has_max = std::isfinite(max);
  std::string what = type == ParamType::RealList ? "a list of numbers, each " : "";
  if (type == ParamType::Integer) what = "an integer ";
  if (type == ParamType::Real) what = "a number ";
  if (has_min && has_max)
    return what + "in " + (min_open ? "(" : "[") + number(min) + ", " + number(max) +
           (max_open ? ")" : "]");
  if (has_min) return what + (min_open ? "> " : ">= ") + number(min);
  if (has_max) return what + (max_open ? "< " : "<= ") + number(max);
  return what.empty() ? "any value" : what.substr(0, what.size() - 1);
}

const char* type_name(ParamType t) {
  switch (t) {
    case ParamType::Real:
      return "real";
    case ParamType::Integer:
      return "integer";
    case ParamType::Boolean:
      return "boolean";
    case ParamType::String:
      return "string";
    case ParamType::RealList:
      return "list of reals";
  }
  return "?";
}

Parameter real_param(std::string key, double def, std::string unit, double min, double max,
                     std::string doc, bool min_open, bool max_open) {
  return {std::move(key),
          ParamType::Real,
          fmt::format("{}", def),
          std::move(unit),
          min,
          max,
          min_open,
          max_open,
          {},
          std::move(doc)};
}

Parameter int_param(std::string key, long long def, long long min, long long max, std::string doc) {
  return {std::move(key),
          ParamType::Integer,
          fmt::format("{}", def),
          "-",
          static_cast<double>(min),
          static_cast<double>(max),
          false,
          false,
          {},
          std::move(doc)};
}

Parameter bool_param(std::string key, bool def, std::string doc) {
  Parameter p;
  p.key = std::move(key);
  p.type = ParamType::Boolean;
  p.default_value = def ? "true" : "false";
  p.unit = "-";
  p.doc = std::move(doc);
  return p;
}

Parameter string_param(std::string key, std::string def, std::vector<std::string> choices,
                       std::string doc) {
  Parameter p;
  p.key = std::move(key);
  p.type = ParamType::String;
  p.default_value = "\"" + def + "\"";
  p.unit = "-";
  p.choices = std::move(choices);
  p.doc = std::move(doc);
  return p;
}

Parameter list_param(std::string key, std::string def, std::string unit, double min, double max,
                     std::string doc, bool min_open) {
  Parameter p;
  p.key = std::move(key);
  p.type = ParamType::RealList;
  p.default_value = std::move(def);
  p.unit = std::move(unit);
  p.min = min;
  p.max = max;
  p.min_open = min_open;
  p.doc = std::move(doc);
  return p;
}

}  // namespace granflow
