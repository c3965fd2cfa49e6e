#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "io/grids_h5.hpp"

using namespace ogm;

namespace {
std::filesystem::path tmpFile(const std::string& name) {
  const auto d = std::filesystem::path(OGM_BINARY_DIR) / "test_tmp" / "grids_h5";
  std::filesystem::create_directories(d);
  return d / name;
}
core::Frame frame(const core::GridSpec& s, int step) {
  core::Frame f;
  f.step = step;
  f.time = 0.1 * step;
  f.ego_pose = {1.0 + step, -2.0, 0.25 * step};
  f.eogm = core::EvidentialGrid(s);
  f.smgm = core::SemanticGrid(s);
  f.dynamic_mask.assign(s.cellCount(), 0);
  for (std::size_t i = 0; i < s.cellCount(); ++i) {
    f.eogm.occ[i] = static_cast<float>((i * 7 + step) % 10) / 20.f;
    f.eogm.free[i] = static_cast<float>((i * 3 + step) % 10) / 20.f;
    f.smgm.ids[i] = static_cast<std::uint8_t>((i + step) % 12);
    f.dynamic_mask[i] = (i + step) % 5 == 0;
  }
  for (int k = 0; k < step + 1; ++k) {
    core::AgentRecord a;
    a.id = static_cast<std::uint32_t>(10 + k);
    a.cls = static_cast<core::AgentClass>(k % 4);
    a.x = 1.5f * k;
    a.y = -0.5f;
    a.yaw = 0.1f;
    a.length = 4.f;
    a.width = 2.f;
    a.speed = 3.f;
    f.agents.push_back(a);
  }
  return f;
}
}  // namespace

TEST(GridsH5, RoundTrip) {
  const core::GridSpec s{6, 5, 0.5};
  const auto p = tmpFile("round.h5");
  io::GridsAttributes a;
  a.grid = s;
  a.max_agents = 2;  // frame 2 has 3 agents: the nearest 2 are kept
  a.conflict = true;
  a.grid_config = R"({"alpha":0.9})";
  a.source = "unit test";
  std::vector<core::Frame> frames{frame(s, 0), frame(s, 1), frame(s, 2)};
  {
    io::GridsWriter w(p, a);
    for (const auto& f : frames) {
      std::vector<float> k(s.cellCount(), 0.25f * f.step);
      w.append(f, &k);
    }
    EXPECT_EQ(w.frames(), 3u);
    w.close();
  }
  const io::GridsFile g = io::readGrids(p);
  EXPECT_EQ(g.attributes.grid, s);
  EXPECT_EQ(g.attributes.source, "unit test");
  EXPECT_EQ(g.attributes.grid_config, a.grid_config);
  EXPECT_NE(g.attributes.label_map.find("smgm_classes"), std::string::npos);
  ASSERT_EQ(g.frames.size(), 3u);
  for (std::size_t t = 0; t < 3; ++t) {
    const core::Frame &x = g.frames[t], &y = frames[t];
    EXPECT_EQ(x.step, y.step);
    EXPECT_DOUBLE_EQ(x.time, y.time);
    EXPECT_DOUBLE_EQ(x.ego_pose.yaw, y.ego_pose.yaw);
    EXPECT_EQ(x.eogm.occ, y.eogm.occ);
    EXPECT_EQ(x.eogm.free, y.eogm.free);
    EXPECT_EQ(x.smgm.ids, y.smgm.ids);
    EXPECT_EQ(x.dynamic_mask, y.dynamic_mask);
    ASSERT_EQ(x.agents.size(), std::min<std::size_t>(2, y.agents.size()));
    EXPECT_EQ(x.agents[0].id, 10u);
    EXPECT_FLOAT_EQ(x.agents[0].length, 4.f);
    EXPECT_FLOAT_EQ(g.conflict[t][0], 0.25f * static_cast<float>(t));
  }
}

TEST(GridsH5, EmptyRunAndBadInput) {
  const core::GridSpec s{4, 4, 1.0};
  const auto p = tmpFile("empty.h5");
  {
    io::GridsAttributes a;
    a.grid = s;
    io::GridsWriter w(p, a);
    core::Frame bad = frame(core::GridSpec{3, 3, 1.0}, 0);
    EXPECT_THROW(w.append(bad), core::Error);
  }
  EXPECT_TRUE(io::readGrids(p).frames.empty());
  EXPECT_THROW(io::readGrids(tmpFile("missing.h5")), core::Error);
  const auto junk = tmpFile("junk.h5");
  std::ofstream(junk) << "not hdf5";
  EXPECT_THROW(io::readGrids(junk), core::Error);
  io::GridsAttributes c;
  c.grid = s;
  c.conflict = true;
  io::GridsWriter w(tmpFile("needs_conflict.h5"), c);
  EXPECT_THROW(w.append(frame(s, 0)), core::Error);
}
