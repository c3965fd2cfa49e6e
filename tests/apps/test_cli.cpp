// End-to-end: the real ogmsim binary.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

#include "tests/support/shell.hpp"

namespace {
using Result = ogm_test::ShellResult;
Result run(const std::string& args, const std::string& env = "") { return ogm_test::runOgmsim(args, env); }
int lines(const std::string& s) { return ogm_test::countLines(s); }
}  // namespace

TEST(Cli, HelpListsSubcommands) {
  const auto r = run("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("Subcommands"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("version"), std::string::npos) << r.out;
}

TEST(Cli, VersionNamesAllLibraries) {
  const auto r = run("--version");
  EXPECT_EQ(r.code, 0);
  for (const char* s : {"ogmsim", "SUMO", "Embree", "Mesa", "LibTorch"})
    EXPECT_NE(r.out.find(s), std::string::npos) << r.out;
}

TEST(Cli, UnknownSubcommandOrFlagIsOneLineAndNonZero) {
  auto r = run("frobnicate");
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("frobnicate"), std::string::npos) << r.out;
  r = run("--bogus-flag");
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("--bogus-flag"), std::string::npos) << r.out;
}
