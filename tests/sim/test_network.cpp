#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

#include "core/error.hpp"
#include "sim/network.hpp"
#include "sim_test_util.hpp"

namespace fs = std::filesystem;
using namespace ogm;

namespace {
bool has(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}
}  // namespace

TEST(Network, GridCommandCarriesTheOptions) {
  core::NetworkConfig n;
  n.kind = core::NetworkKind::kGrid;
  n.grid_x = 4;
  n.bike_lanes = true;
  n.perturb_z = 1.5;
  const auto cmd = sim::networkCommand(n, 9);
  ASSERT_FALSE(cmd.empty());
  EXPECT_NE(cmd[0].find("netgenerate"), std::string::npos);
  for (const char* o : {"--grid", "--grid.x-number", "4", "--sidewalks.guess", "--crossings.guess", "--bikelanes.guess",
                        "--tls.guess", "--perturb-z", "--xml-validation"}) {
    EXPECT_TRUE(has(cmd, o)) << o;
  }
  core::NetworkConfig file;
  file.kind = core::NetworkKind::kFile;
  EXPECT_TRUE(sim::networkCommand(file, 1).empty());
}

TEST(Network, HashDependsOnOptionsAndInputsNotOnTrafficSeed) {
  core::NetworkConfig a;
  core::NetworkConfig b = a;
  b.lanes = 2;
  EXPECT_EQ(sim::networkHash(a, 1), sim::networkHash(a, 1));
  EXPECT_NE(sim::networkHash(a, 1), sim::networkHash(b, 1));
  EXPECT_EQ(sim::networkHash(a, 1), sim::networkHash(a, 2));  // grid nets don't use the seed
  core::NetworkConfig r;
  r.kind = core::NetworkKind::kRandom;
  EXPECT_NE(sim::networkHash(r, 1), sim::networkHash(r, 2));

  simtest::TempDir dir("nethash");
  auto cfg = simtest::straightRoads(dir.path);
  const std::string h1 = sim::networkHash(cfg.network, 1);
  simtest::writeFile(cfg.network.edges, R"(<edges><edge id="east" from="A" to="B" numLanes="2"/></edges>)");
  EXPECT_NE(h1, sim::networkHash(cfg.network, 1));
}

TEST(Network, GeneratedNetworksAreCachedByContentHash) {
  simtest::TempDir dir("netcache");
  ::setenv("OGM_CACHE_DIR", dir.path.c_str(), 1);
  core::NetworkConfig n;
  n.grid_x = n.grid_y = 2;
  const fs::path p1 = sim::buildNetwork(n, 1);
  EXPECT_EQ(p1.parent_path(), dir.path / "nets");
  ASSERT_TRUE(fs::is_regular_file(p1));
  const auto t1 = fs::last_write_time(p1);
  const fs::path p2 = sim::buildNetwork(n, 1);
  EXPECT_EQ(p1, p2);
  EXPECT_EQ(t1, fs::last_write_time(p2));  // not regenerated
  n.lanes = 2;
  EXPECT_NE(sim::buildNetwork(n, 1), p1);
  // No temporary files left behind.
  for (const auto& e : fs::directory_iterator(dir.path / "nets")) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
  ::unsetenv("OGM_CACHE_DIR");
}

TEST(Network, MalformedPlainInputNamesTheToolAndItsError) {
  simtest::TempDir dir("netbad");
  ::setenv("OGM_CACHE_DIR", dir.path.c_str(), 1);
  auto cfg = simtest::straightRoads(dir.path);
  simtest::writeFile(cfg.network.edges, R"(<edges><edge id="x" from="A" to="NOPE"/></edges>)");
  try {
    sim::buildNetwork(cfg.network, 1);
    FAIL() << "expected core::Error";
  } catch (const core::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("netconvert"), std::string::npos) << m;
    EXPECT_NE(m.find("NOPE"), std::string::npos) << m;
  }
  core::NetworkConfig f;
  f.kind = core::NetworkKind::kFile;
  f.file = dir.path / "missing.net.xml";
  EXPECT_THROW(sim::buildNetwork(f, 1), core::Error);
  ::unsetenv("OGM_CACHE_DIR");
}
