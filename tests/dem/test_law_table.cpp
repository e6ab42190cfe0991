// The table of normal laws (dem/contact/normal_law_table.hpp): the choices and description
// docs/config.md gives for dem.normal_model are the table's, and each name dispatches to its law.
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "granflow/dem/contact/normal_law_table.hpp"

namespace granflow::dem::test {
namespace {

/// The row of `key` in docs/config.md ("" if none).
std::string config_row(const std::string& key) {
  std::ifstream in(GRANFLOW_SOURCE_DIR "/docs/config.md");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("| `" + key + "` |", 0) == 0) return line;
  return "";
}

/// The choices of a row's "one of a, b, c" cell.
std::vector<std::string> listed_choices(const std::string& row) {
  const std::string lead = "one of ";
  const auto at = row.find(lead);
  if (at == std::string::npos) return {};
  const std::string list = row.substr(at + lead.size(), row.find(" |", at) - at - lead.size());
  std::vector<std::string> out;
  for (std::size_t b = 0; b <= list.size();) {
    const std::size_t e = std::min(list.find(", ", b), list.size());
    out.push_back(list.substr(b, e - b));
    b = e + 2;
  }
  return out;
}

}  // namespace

TEST(NormalLawTable, ConfigReferenceListsTheTablesLaws) {
  const std::string row = config_row("dem.normal_model");
  ASSERT_FALSE(row.empty()) << "docs/config.md has no row for dem.normal_model";
  EXPECT_EQ(listed_choices(row), normal_law_names());
  EXPECT_NE(row.find("Normal law: " + normal_law_labels()), std::string::npos) << row;
}

TEST(NormalLawTable, EachNameSelectsItsLaw) {
  for (const std::string& name : normal_law_names())
    EXPECT_EQ(with_normal_law(normal_model_named(name),
                              []<class Law>() { return std::string(Law::kName); }),
              name);
  EXPECT_EQ(normal_model_named("hertz"), NormalModel::Hertz);
  EXPECT_EQ(normal_model_named("linear"), NormalModel::Linear);
  EXPECT_TRUE(normal_law_has_lanes(NormalModel::Hertz));
  EXPECT_FALSE(normal_law_has_lanes(NormalModel::Linear));
}

}  // namespace granflow::dem::test
