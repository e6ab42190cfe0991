#include "granflow/study/sweep_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "granflow/core/error.hpp"
#include "granflow/io/atomic_file.hpp"
#include "granflow/study/paper_numbers.hpp"

namespace granflow {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

struct Column {
  std::string key;
  std::string unit;
  bool paper = false;  // a "paper_<key>" column follows
};

struct Layout {
  std::vector<std::string> params;
  std::vector<Column> measures;
  std::vector<std::vector<PaperFigure>> figures;  // per row
  std::set<std::string> sources;
};

/// The unit a key's suffix names (docs/measures.md), for measures read without units.
std::string unit_of_key(const std::string& key) {
  static const std::pair<const char*, const char*> suffixes[] = {
      {"_m_s", "m/s"}, {"_cm2", "cm^2"}, {"_m2", "m^2"}, {"_deg", "deg"}, {"_m", "m"}, {"_s", "s"}};
  for (const auto& [suffix, unit] : suffixes) {
    const std::string s(suffix);
    if (key.size() > s.size() && key.compare(key.size() - s.size(), s.size(), s) == 0) return unit;
  }
  return "";
}

Layout layout(const std::vector<SweepRow>& rows, const SweepTableInfo& info) {
  Layout l;
  for (const auto& r : rows) {
    for (const auto& [k, v] : r.parameters)
      if (std::find(l.params.begin(), l.params.end(), k) == l.params.end()) l.params.push_back(k);
    for (const auto& q : r.measures) {
      const bool seen = std::any_of(l.measures.begin(), l.measures.end(),
                                    [&](const Column& c) { return c.key == q.name; });
      if (!seen)
        l.measures.push_back({q.name, q.unit.empty() ? unit_of_key(q.name) : q.unit, false});
    }
    auto params = r.parameters;
    for (const auto& kv : info.base_parameters)
      if (std::none_of(params.begin(), params.end(),
                       [&](const auto& p) { return p.first == kv.first; }))
        params.push_back(kv);
    l.figures.push_back(paper_figures(info.case_type, info.method, params));
    for (const auto& f : l.figures.back()) {
      l.sources.insert(f.source);
      bool found = false;
      for (auto& c : l.measures)
        if (c.key == f.measure) c.paper = found = true;
      if (!found) l.measures.push_back({f.measure, unit_of_key(f.measure), true});
    }
  }
  return l;
}

double param_of(const SweepRow& r, const std::string& key) {
  for (const auto& [k, v] : r.parameters)
    if (k == key) return v;
  return nan;
}

double measure_of(const SweepRow& r, const std::string& key) {
  for (const auto& q : r.measures)
    if (q.name == key) return q.value;
  return nan;
}

double paper_of(const std::vector<PaperFigure>& figs, const std::string& key) {
  for (const auto& f : figs)
    if (f.measure == key) return f.value;
  return nan;
}

std::string num(double v) {
  return std::isfinite(v) ? fmt::format("{:.6g}", v) : std::string();
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

std::string sweep_table_csv(const std::vector<SweepRow>& rows, const SweepTableInfo& info) {
  const Layout l = layout(rows, info);
  std::string out = "run";
  for (const auto& p : l.params) out += "," + csv_field(p);
  for (const auto& c : l.measures) {
    out += "," + csv_field(c.key);
    if (c.paper) out += ",paper_" + csv_field(c.key);
  }
  out += "\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    out += csv_field(rows[i].run);
    for (const auto& p : l.params) out += "," + num(param_of(rows[i], p));
    for (const auto& c : l.measures) {
      out += "," + num(measure_of(rows[i], c.key));
      if (c.paper) out += "," + num(paper_of(l.figures[i], c.key));
    }
    out += "\n";
  }
  return out;
}

std::string sweep_table_markdown(const std::vector<SweepRow>& rows, const SweepTableInfo& info) {
  const Layout l = layout(rows, info);
  std::string out = fmt::format("# Sweep: {} ({})\n\n", info.case_type, info.method);
  std::string head = "| run |", rule = "|---|";
  for (const auto& p : l.params) {
    head += " " + p + " |";
    rule += "---:|";
  }
  for (const auto& c : l.measures) {
    head += " " + c.key + (c.unit.empty() ? "" : " [" + c.unit + "]") + " |";
    rule += "---:|";
    if (c.paper) {
      head += " paper " + c.key + " |";
      rule += "---:|";
    }
  }
  out += head + "\n" + rule + "\n";
  auto cell = [](double v) {
    return std::isfinite(v) ? fmt::format("{:.4g}", v) : std::string("–");
  };
  for (std::size_t i = 0; i < rows.size(); ++i) {
    std::string line = "| " + rows[i].run + " |";
    for (const auto& p : l.params) line += " " + cell(param_of(rows[i], p)) + " |";
    for (const auto& c : l.measures) {
      line += " " + cell(measure_of(rows[i], c.key)) + " |";
      if (c.paper) line += " " + cell(paper_of(l.figures[i], c.key)) + " |";
    }
    out += line + "\n";
  }
  if (!l.sources.empty()) {
    out += "\nPaper's figures (PHYSICS.md §3):\n";
    for (const auto& s : l.sources) out += "- " + s + "\n";
    out +=
        "\nThe paper's discrepancy is measured against its digitised experimental profile, which "
        "is "
        "not public; ours is against the reference profile given to the run "
        "(analysis.reference_profile), so the two compare only when that reference is the "
        "experiment's.\n";
  }
  const auto facts = experiment_facts(info.case_type);
  if (!facts.empty()) {
    out += "\nKnown facts of the experiment:\n";
    for (const auto& f : facts)
      out += fmt::format("- {} = {:.4g} ({})\n", f.measure, f.value, f.source);
  }
  return out;
}

void write_sweep_tables(const std::filesystem::path& dir, const std::vector<SweepRow>& rows,
                        const SweepTableInfo& info) {
  write_file_atomic(dir / "table.csv", sweep_table_csv(rows, info));
  write_file_atomic(dir / "table.md", sweep_table_markdown(rows, info));
}

RunSummary read_run_summary(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot open the run summary");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string() + ": not valid JSON: " + e.what());
  }
  RunSummary s;
  s.method = j.value("method", "");
  s.case_type = j.value("case", "");
  if (j.contains("measures") && j["measures"].is_object()) {
    for (const auto& [k, v] : j["measures"].items()) {
      Quantity q{k, nan, "", ""};
      const nlohmann::json* val = &v;
      if (v.is_object()) {
        if (v.contains("unit") && v["unit"].is_string()) q.unit = v["unit"].get<std::string>();
        if (v.contains("note") && v["note"].is_string()) q.note = v["note"].get<std::string>();
        val = v.contains("value") ? &v["value"] : nullptr;
      }
      if (val != nullptr && val->is_string()) continue;  // a label (the drum's regime)
      if (val != nullptr && val->is_number())
        q.value = val->get<double>();
      else if (val != nullptr && !val->is_null())
        throw InputError(fmt::format("{}: measures.{} is not a number", path.string(), k));
      s.measures.push_back(q);
    }
  }
  return s;
}

}  // namespace granflow
