#include <gtest/gtest.h>

#include <fstream>

#include "io/yaml.hpp"
#include "tests/support/shell.hpp"

using namespace ogm;
namespace fs = std::filesystem;

namespace {
using ogm_test::writeTmp;
}  // namespace

TEST(Yaml, UnknownKeyNamesKeyFileAndLine) {
  const auto f = writeTmp("ogm_test_yaml_keys.yaml", "a: 1\nbogus: 2\n");
  const auto n = io::loadYamlFile(f);
  try {
    io::checkKeys(f, n, "root", {"a", "b"});
    FAIL() << "no error";
  } catch (const core::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bogus"), std::string::npos) << m;
    EXPECT_NE(m.find(":2:"), std::string::npos) << m;
    EXPECT_NE(m.find(f.string()), std::string::npos) << m;
  }
}

TEST(Yaml, TypedReadAndSyntaxError) {
  const auto f = writeTmp("ogm_test_yaml_read.yaml", "x: 2.5\ny: hello\n");
  const auto n = io::loadYamlFile(f);
  double x = 0;
  EXPECT_TRUE(io::read(f, n, "x", x));
  EXPECT_DOUBLE_EQ(x, 2.5);
  double y = 0;
  EXPECT_THROW(io::read(f, n, "y", y), core::Error);
  EXPECT_FALSE(io::read(f, n, "z", y));
  const auto bad = writeTmp("ogm_test_yaml_bad.yaml", "a: [1, 2\n");
  EXPECT_THROW(io::loadYamlFile(bad), core::Error);
  EXPECT_THROW(io::loadYamlFile("/nonexistent/x.yaml"), core::Error);
}
