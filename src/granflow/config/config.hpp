#pragma once
// A validated, fully resolved case configuration: every key of the parameter table has a value
// (from the file, a --set override, or the default), with the place it came from.
#include <cstdint>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "granflow/config/parameter.hpp"
#include "granflow/core/error.hpp"

namespace granflow {

using ConfigValue = std::variant<double, std::int64_t, bool, std::string, std::vector<double>>;

class Config {
 public:
  /// Parses a TOML case file, applies `overrides` ("key=value"), validates every key against
  /// `table` and fills the defaults. Throws InputError naming file:line, key, value, allowed.
  static Config load_file(const std::string& path, const ParameterTable& table,
                          const std::vector<std::string>& overrides = {});
  static Config load_string(const std::string& text, const std::string& source_name,
                            const ParameterTable& table,
                            const std::vector<std::string>& overrides = {});

  double real(const std::string& key) const;
  std::int64_t integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  const std::string& string(const std::string& key) const;
  const std::vector<double>& reals(const std::string& key) const;

  /// Where a key's value came from: "case.toml:12", "--set", or "default".
  std::string where(const std::string& key) const;
  /// Throws InputError "<where>: <key> = <value>: <message>" for a check across keys.
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  /// The value as TOML text.
  std::string text(const std::string& key) const;

  /// The resolved case as TOML, every default filled in, grouped by table.
  std::string to_toml() const;
  /// "key = value" lines of every key in table order, with no comments: what a checkpoint's
  /// case digest is taken of (so a case reloaded from its resolved file has the same digest).
  std::string canonical_text() const;
  const std::string& source_name() const { return source_; }
  const ParameterTable& table() const { return *table_; }

 private:
  struct Entry {
    ConfigValue value;
    std::string origin;
  };
  const Entry& entry(const std::string& key, ParamType type) const;
  void set(const Parameter& p, ConfigValue value, std::string origin);

  const ParameterTable* table_ = nullptr;
  std::string source_;
  std::map<std::string, Entry> values_;
};

/// The Markdown config reference (docs/config.md) generated from a table.
std::string config_reference_markdown(const ParameterTable& table);

}  // namespace granflow
