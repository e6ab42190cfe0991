#include "granflow/config/config.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace granflow {

namespace {

const Parameter* find_param(const ParameterTable& table, const std::string& key) {
  for (const auto& p : table)
    if (p.key == key) return &p;
  return nullptr;
}

std::string origin_of(const std::string& source, const toml::node& node) {
  const auto& src = node.source();
  if (src.begin.line == 0) return source;
  return fmt::format("{}:{}", source, src.begin.line);
}

std::string value_text(const ConfigValue& v) {
  struct Visitor {
    std::string operator()(double d) const {
      std::string s = fmt::format("{}", d);
      if (std::isfinite(d) && s.find_first_of(".eEn") == std::string::npos) s += ".0";
      return s;
    }
    std::string operator()(std::int64_t i) const { return fmt::format("{}", i); }
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(const std::string& s) const {
      std::string out = "\"";
      for (char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
      }
      return out + "\"";
    }
    std::string operator()(const std::vector<double>& l) const {
      std::string s = "[";
      for (std::size_t i = 0; i < l.size(); ++i) s += (i ? ", " : "") + (*this)(l[i]);
      return s + "]";
    }
  };
  return std::visit(Visitor{}, v);
}

std::string node_text(const toml::node& node) {
  std::ostringstream os;
  if (auto s = node.as_string())
    os << '"' << s->get() << '"';
  else if (node.is_table())
    os << "{table}";
  else
    node.visit([&](auto&& n) { os << n; });
  return os.str();
}

[[noreturn]] void bad(const std::string& where, const Parameter& p, const std::string& value,
                      const std::string& why) {
  throw InputError(
      fmt::format("{}: {} = {}: {}; allowed: {}", where, p.key, value, why, p.allowed()));
}

bool in_range(const Parameter& p, double v) {
  if (!std::isfinite(v)) return false;
  if (p.min_open ? !(v > p.min) : !(v >= p.min)) return false;
  if (p.max_open ? !(v < p.max) : !(v <= p.max)) return false;
  return true;
}

/// Converts a TOML node to the parameter's type and checks its range; throws on mismatch.
ConfigValue convert(const Parameter& p, const toml::node& node, const std::string& where) {
  const std::string shown = node_text(node);
  auto number = [&](const toml::node& n, double& out) {
    if (auto d = n.as_floating_point()) {
      out = d->get();
      return true;
    }
    if (auto i = n.as_integer()) {
      out = static_cast<double>(i->get());
      return true;
    }
    return false;
  };
  switch (p.type) {
    case ParamType::Real: {
      double v;
      if (!number(node, v)) bad(where, p, shown, "expected a number");
      if (!in_range(p, v)) bad(where, p, shown, "out of range");
      return v;
    }
    case ParamType::Integer: {
      auto i = node.as_integer();
      if (!i) bad(where, p, shown, "expected an integer");
      if (!in_range(p, static_cast<double>(i->get()))) bad(where, p, shown, "out of range");
      return static_cast<std::int64_t>(i->get());
    }
    case ParamType::Boolean: {
      auto b = node.as_boolean();
      if (!b) bad(where, p, shown, "expected true or false");
      return b->get();
    }
    case ParamType::String: {
      auto s = node.as_string();
      if (!s) bad(where, p, shown, "expected a string");
      std::string v = s->get();
      if (!p.choices.empty()) {
        bool ok = false;
        for (const auto& c : p.choices) ok = ok || c == v;
        if (!ok) bad(where, p, shown, "not a known choice");
      }
      return v;
    }
    case ParamType::RealList: {
      auto a = node.as_array();
      if (!a) bad(where, p, shown, "expected a list of numbers");
      std::vector<double> out;
      for (const auto& el : *a) {
        double v;
        if (!number(el, v)) bad(where, p, shown, "expected a list of numbers");
        if (!in_range(p, v)) bad(where, p, shown, "an element is out of range");
        out.push_back(v);
      }
      if (out.empty()) bad(where, p, shown, "the list is empty");
      return out;
    }
  }
  bad(where, p, shown, "unsupported type");
}

toml::table parse_toml(const std::string& text, const std::string& source) {
  try {
    return toml::parse(std::string_view(text), std::string_view(source));
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: malformed TOML: {}", source, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
}

/// Visits every leaf of a TOML table with its dotted key.
template <class F>
void for_each_leaf(const toml::table& t, const std::string& prefix, F&& f) {
  for (auto&& [k, v] : t) {
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (auto sub = v.as_table())
      for_each_leaf(*sub, key, f);
    else
      f(key, v);
  }
}

std::string suggestion(const ParameterTable& table, const std::string& key) {
  // Suggest a key with the same last component, or in the same table.
  const auto dot = key.rfind('.');
  const std::string leaf = dot == std::string::npos ? key : key.substr(dot + 1);
  for (const auto& p : table) {
    const auto pd = p.key.rfind('.');
    if (p.key.substr(pd == std::string::npos ? 0 : pd + 1) == leaf)
      return fmt::format(" (did you mean '{}'?)", p.key);
  }
  std::string section = dot == std::string::npos ? "" : key.substr(0, dot + 1);
  std::string known;
  for (const auto& p : table)
    if (!section.empty() && p.key.rfind(section, 0) == 0)
      known += (known.empty() ? "" : ", ") + p.key;
  if (!known.empty()) return " (known keys in this table: " + known + ")";
  return " (see docs/config.md for the known keys)";
}

}  // namespace

void Config::set(const Parameter& p, ConfigValue value, std::string origin) {
  values_[p.key] = Entry{std::move(value), std::move(origin)};
}

Config Config::load_file(const std::string& path, const ParameterTable& table,
                         const std::vector<std::string>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open the case file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return load_string(ss.str(), path, table, overrides);
}

Config Config::load_string(const std::string& text, const std::string& source_name,
                           const ParameterTable& table, const std::vector<std::string>& overrides) {
  Config cfg;
  cfg.table_ = &table;
  cfg.source_ = source_name;
  const toml::table doc = parse_toml(text, source_name);
  for_each_leaf(doc, "", [&](const std::string& key, const toml::node& node) {
    const std::string where = origin_of(source_name, node);
    const Parameter* p = find_param(table, key);
    if (!p)
      throw InputError(fmt::format("{}: unknown key '{}'{}", where, key, suggestion(table, key)));
    cfg.set(*p, convert(*p, node, where), where);
  });
  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError(fmt::format("--set {}: expected key=value", o));
    const std::string key = o.substr(0, eq), value = o.substr(eq + 1);
    const Parameter* p = find_param(table, key);
    if (!p) throw InputError(fmt::format("--set: unknown key '{}'{}", key, suggestion(table, key)));
    std::string literal = value;
    if (p->type == ParamType::String && (value.empty() || value.front() != '"'))
      literal = "\"" + value + "\"";
    toml::table t;
    try {
      t = toml::parse(std::string_view("v = " + literal), std::string_view("--set"));
    } catch (const toml::parse_error&) {
      bad("--set", *p, value, "not a valid value");
    }
    cfg.set(*p, convert(*p, *t.get("v"), "--set"), "--set");
  }
  for (const auto& p : table) {
    if (cfg.values_.count(p.key)) continue;
    const toml::table t = parse_toml("v = " + p.default_value, "default of " + p.key);
    cfg.set(p, convert(p, *t.get("v"), "default"), "default");
  }
  return cfg;
}

const Config::Entry& Config::entry(const std::string& key, ParamType type) const {
  const auto it = values_.find(key);
  if (it == values_.end())
    throw std::logic_error("granflow bug: key '" + key + "' is not in the parameter table");
  const Parameter* p = find_param(*table_, key);
  if (p->type != type)
    throw std::logic_error("granflow bug: key '" + key + "' read as " + type_name(type) +
                           " but declared " + type_name(p->type));
  return it->second;
}

double Config::real(const std::string& key) const {
  return std::get<double>(entry(key, ParamType::Real).value);
}
std::int64_t Config::integer(const std::string& key) const {
  return std::get<std::int64_t>(entry(key, ParamType::Integer).value);
}
bool Config::boolean(const std::string& key) const {
  return std::get<bool>(entry(key, ParamType::Boolean).value);
}
const std::string& Config::string(const std::string& key) const {
  return std::get<std::string>(entry(key, ParamType::String).value);
}
const std::vector<double>& Config::reals(const std::string& key) const {
  return std::get<std::vector<double>>(entry(key, ParamType::RealList).value);
}

std::string Config::where(const std::string& key) const {
  const auto it = values_.find(key);
  return it == values_.end() ? source_ : it->second.origin;
}

std::string Config::text(const std::string& key) const {
  const auto it = values_.find(key);
  return it == values_.end() ? "?" : value_text(it->second.value);
}

void Config::fail(const std::string& key, const std::string& message) const {
  throw InputError(fmt::format("{}: {} = {}: {}", where(key), key, text(key), message));
}

std::string Config::to_toml() const {
  // Group keys by their table (everything before the last dot).
  std::map<std::string, std::vector<const Parameter*>> groups;
  for (const auto& p : *table_) {
    const auto dot = p.key.rfind('.');
    groups[dot == std::string::npos ? "" : p.key.substr(0, dot)].push_back(&p);
  }
  std::string out = "# Resolved case: every key with its value (defaults filled in).\n";
  for (const auto& [section, params] : groups) {
    if (!section.empty()) out += "\n[" + section + "]\n";
    for (const Parameter* p : params) {
      const auto dot = p->key.rfind('.');
      const std::string leaf = dot == std::string::npos ? p->key : p->key.substr(dot + 1);
      const auto& e = values_.at(p->key);
      out += fmt::format("{} = {}  # {}{}\n", leaf, value_text(e.value), p->unit,
                         e.origin == "default" ? " (default)" : "");
    }
  }
  return out;
}

std::string Config::canonical_text() const {
  std::string out;
  for (const auto& p : *table_) out += p.key + " = " + value_text(values_.at(p.key).value) + "\n";
  return out;
}

std::string config_reference_markdown(const ParameterTable& table) {
  std::map<std::string, std::vector<const Parameter*>> groups;
  for (const auto& p : table) {
    const auto dot = p.key.rfind('.');
    groups[dot == std::string::npos ? "" : p.key.substr(0, dot)].push_back(&p);
  }
  std::string out =
      "# granflow case-file reference\n\n"
      "Generated from the parameter table by `granflow config-reference`; a test keeps this file\n"
      "in step with the code. Every key is optional: a missing key takes its default. Unknown\n"
      "keys, wrong types and out-of-range values are errors (exit 2) naming file:line, key, value\n"
      "and what is allowed. Any key can be overridden with `--set key=value`.\n";
  for (const auto& [section, params] : groups) {
    out += "\n## [" + section +
           "]\n\n| key | type | default | unit | allowed | description |\n"
           "|---|---|---|---|---|---|\n";
    for (const Parameter* p : params)
      out += fmt::format("| `{}` | {} | `{}` | {} | {} | {} |\n", p->key, type_name(p->type),
                         p->default_value, p->unit, p->allowed(), p->doc);
  }
  return out;
}

}  // namespace granflow
