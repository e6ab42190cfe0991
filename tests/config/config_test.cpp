// The case-file loader: types, ranges, unknown keys, overrides, defaults, and messages that name
// file:line, key, value and what is allowed.
#include "granflow/config/config.hpp"

#include <gtest/gtest.h>

#include "granflow/config/common_parameters.hpp"

namespace granflow {
namespace {

const ParameterTable& table() {
  static const ParameterTable t = [] {
    ParameterTable t = common_parameters();
    t.push_back(list_param("test.diameters", "[0.0016, 0.003]", "m", 0, 1, "diameters", true));
    t.push_back(int_param("test.count", 3, 1, 10, "a count"));
    return t;
  }();
  return t;
}

std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    Config::load_string(text, "case.toml", table(), overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, DefaultsFillEveryKey) {
  const Config cfg = Config::load_string("", "case.toml", table());
  EXPECT_DOUBLE_EQ(cfg.real("column.width"), 0.20);
  EXPECT_EQ(cfg.string("case.method"), "dem");
  EXPECT_EQ(cfg.integer("case.dimension"), 2);
  EXPECT_TRUE(cfg.boolean("output.frames"));
  EXPECT_EQ(cfg.reals("test.diameters"), (std::vector<double>{0.0016, 0.003}));
  EXPECT_EQ(cfg.where("column.width"), "default");
}

TEST(Config, ReadsValuesAndRemembersTheirLine) {
  const Config cfg = Config::load_string("[case]\nmethod = \"sph\"\n\n[column]\nwidth = 0.3\n",
                                         "case.toml", table());
  EXPECT_EQ(cfg.string("case.method"), "sph");
  EXPECT_DOUBLE_EQ(cfg.real("column.width"), 0.3);
  EXPECT_EQ(cfg.where("column.width"), "case.toml:5");
}

TEST(Config, IntegerIsAcceptedWhereARealBelongs) {
  const Config cfg = Config::load_string("[column]\nwidth = 1\n", "case.toml", table());
  EXPECT_DOUBLE_EQ(cfg.real("column.width"), 1.0);
}

TEST(Config, UnknownKeyNamesFileLineAndKey) {
  const std::string e = error_of("[column]\nwidht = 0.3\n");
  EXPECT_NE(e.find("case.toml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("column.widht"), std::string::npos) << e;
  EXPECT_NE(e.find("column.width"), std::string::npos) << e;  // the suggestion lists the table
}

TEST(Config, StringWhereANumberBelongs) {
  const std::string e = error_of("[material]\nyoungs_modulus = \"soft\"\n");
  EXPECT_NE(e.find("case.toml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("material.youngs_modulus"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a number"), std::string::npos) << e;
  EXPECT_NE(e.find("> 0"), std::string::npos) << e;
}

TEST(Config, NegativeYoungsModulusIsOutOfRange) {
  const std::string e = error_of("[material]\n\nyoungs_modulus = -5e6\n");
  EXPECT_NE(e.find("case.toml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  EXPECT_NE(e.find("> 0"), std::string::npos) << e;
}

TEST(Config, PoissonRatioOfOneHalfIsRejected) {
  const std::string e = error_of("[material]\npoisson_ratio = 0.5\n");
  EXPECT_NE(e.find("material.poisson_ratio = 0.5"), std::string::npos) << e;
  EXPECT_NE(e.find("(-1, 0.5)"), std::string::npos) << e;
  EXPECT_EQ(error_of("[material]\npoisson_ratio = 0.4999\n"), "");
}

TEST(Config, ChoicesAreEnforced) {
  const std::string e = error_of("[case]\nmethod = \"fem\"\n");
  EXPECT_NE(e.find("one of dem, sph"), std::string::npos) << e;
}

TEST(Config, IntegersAndListsAreChecked) {
  EXPECT_NE(error_of("[test]\ncount = 2.5\n").find("expected an integer"), std::string::npos);
  EXPECT_NE(error_of("[test]\ncount = 11\n").find("[1, 10]"), std::string::npos);
  EXPECT_NE(error_of("[test]\ndiameters = [0.001, -1]\n").find("out of range"), std::string::npos);
  EXPECT_NE(error_of("[test]\ndiameters = []\n").find("empty"), std::string::npos);
}

TEST(Config, MalformedTomlNamesTheLine) {
  const std::string e = error_of("[case]\nmethod = \n");
  EXPECT_NE(e.find("case.toml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("malformed TOML"), std::string::npos) << e;
}

TEST(Config, OverridesWinAndAreValidated) {
  const Config cfg = Config::load_string("[column]\nwidth = 0.3\n", "case.toml", table(),
                                         {"column.width=0.4", "case.method=sph"});
  EXPECT_DOUBLE_EQ(cfg.real("column.width"), 0.4);
  EXPECT_EQ(cfg.string("case.method"), "sph");
  EXPECT_EQ(cfg.where("column.width"), "--set");
  EXPECT_NE(error_of("", {"column.width=abc"}).find("column.width"), std::string::npos);
  EXPECT_NE(error_of("", {"nokey=1"}).find("unknown key 'nokey'"), std::string::npos);
  EXPECT_NE(error_of("", {"column.width"}).find("key=value"), std::string::npos);
}

TEST(Config, ResolvedTomlRoundTrips) {
  const Config a = Config::load_string("[column]\nwidth = 0.3\n[test]\ndiameters = [0.002]\n",
                                       "case.toml", table());
  const Config b = Config::load_string(a.to_toml(), "resolved.toml", table());
  for (const auto& p : table()) EXPECT_EQ(a.text(p.key), b.text(p.key)) << p.key;
  EXPECT_EQ(a.canonical_text(), b.canonical_text());  // the checkpoint digest survives reload
}

TEST(Config, FailNamesOriginKeyAndValue) {
  const Config cfg = Config::load_string("[column]\nwidth = 0.7\n", "case.toml", table());
  try {
    cfg.fail("column.width", "the column must fit on the floor");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "case.toml:2: column.width = 0.7: the column must fit on the floor");
  }
}

TEST(Config, EveryDefaultIsValid) {
  // load_string validates each default through the same path as a user's value.
  EXPECT_NO_THROW(Config::load_string("", "empty.toml", table()));
}

}  // namespace
}  // namespace granflow
