#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <random>

#include "core/error.hpp"
#include "io/dataset.hpp"
#include "io/h5_detail.hpp"
#include "io/hash.hpp"

using namespace ogm;
namespace fs = std::filesystem;

namespace {

const core::GridSpec kGrid{12, 16, 0.5};  // H = 12, W = 16: non-square catches H/W swaps
constexpr int kM = 3;

core::Sequence makeSequence(std::uint64_t seed, int start, int n_agents = 5) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::uniform_real_distribution<float> u(0.f, 0.5f);
  core::Sequence s;
  s.scenario = "scen-" + std::to_string(seed % 3);
  s.run_seed = seed;
  s.start_step = start;
  for (int t = 0; t < core::kSequenceLength; ++t) {
    core::Frame f;
    f.step = start + t;
    f.ego_pose = {1.0 * t + seed, -2.0 * t, 0.01 * t};
    f.eogm = core::EvidentialGrid(kGrid);
    f.smgm = core::SemanticGrid(kGrid);
    f.dynamic_mask.assign(kGrid.cellCount(), 0);
    for (std::size_t i = 0; i < kGrid.cellCount(); ++i) {
      f.eogm.occ[i] = u(rng);
      f.eogm.free[i] = u(rng);
      f.smgm.ids[i] = static_cast<std::uint8_t>(rng() % 12);
      f.dynamic_mask[i] = static_cast<std::uint8_t>(rng() % 2);
    }
    for (int a = 0; a < n_agents; ++a) {
      core::AgentRecord r;
      r.id = static_cast<std::uint32_t>(10 + a);
      r.cls = static_cast<core::AgentClass>(a % 4);
      r.x = 2.f * static_cast<float>(n_agents - a);  // farthest first: the writer must sort
      r.y = 0.5f;
      r.yaw = 0.1f * a;
      r.length = 4.f;
      r.width = 2.f;
      r.speed = 3.f + a;
      f.agents.push_back(r);
    }
    s.frames.push_back(std::move(f));
  }
  return s;
}

io::DatasetAttributes attrs() {
  io::DatasetAttributes a;
  a.grid = kGrid;
  a.max_agents = kM;
  a.sensor_preset = "waymo-top";
  a.scenario_hashes = R"({"scen-0":"abc"})";
  a.provenance = R"({"ogmsim":"test"})";
  a.extra["note"] = "hello";
  return a;
}

fs::path tmp(const std::string& name) { return fs::temp_directory_path() / ("ogm_test_dataset_" + name); }

void expectSame(const core::Sequence& a, const core::Sequence& b) {
  EXPECT_EQ(a.scenario, b.scenario);
  EXPECT_EQ(a.run_seed, b.run_seed);
  EXPECT_EQ(a.start_step, b.start_step);
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (std::size_t t = 0; t < a.frames.size(); ++t) {
    EXPECT_EQ(a.frames[t].eogm.occ, b.frames[t].eogm.occ);
    EXPECT_EQ(a.frames[t].eogm.free, b.frames[t].eogm.free);
    EXPECT_EQ(a.frames[t].smgm.ids, b.frames[t].smgm.ids);
    EXPECT_EQ(a.frames[t].dynamic_mask, b.frames[t].dynamic_mask);
    EXPECT_DOUBLE_EQ(a.frames[t].ego_pose.x, b.frames[t].ego_pose.x);
    EXPECT_DOUBLE_EQ(a.frames[t].ego_pose.yaw, b.frames[t].ego_pose.yaw);
  }
}

int system2(const std::string& cmd) {
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

}  // namespace

TEST(Dataset, RoundTripShapesAndValues) {
  const fs::path p = tmp("roundtrip.h5");
  std::vector<core::Sequence> train = {makeSequence(1, 0), makeSequence(2, 10), makeSequence(3, 20)};
  const core::Sequence val = makeSequence(4, 5);
  {
    io::DatasetWriter w(p, attrs());
    for (const auto& s : train) w.append(io::Split::kTrain, s);
    w.append(io::Split::kVal, val);
    EXPECT_EQ(w.size(io::Split::kTrain), 3u);
    w.close();
  }
  io::DatasetReader r(p);
  EXPECT_EQ(r.size(io::Split::kTrain), 3u);
  EXPECT_EQ(r.size(io::Split::kVal), 1u);
  EXPECT_EQ(r.size(io::Split::kTest), 0u);
  EXPECT_EQ(r.attributes().grid, kGrid);
  EXPECT_EQ(r.attributes().max_agents, kM);
  EXPECT_EQ(r.attributes().sensor_preset, "waymo-top");
  EXPECT_EQ(r.attributes().extra.at("note"), "hello");
  EXPECT_EQ(r.attribute("provenance"), R"({"ogmsim":"test"})");
  EXPECT_NE(r.attributes().label_map.find("fine_to_smgm"), std::string::npos);

  for (std::size_t i = 0; i < 3; ++i) {
    const core::Sequence back = r.sequence(io::Split::kTrain, i);
    expectSame(train[i], back);
    // Nearest kM agents, sorted by distance: ids 14, 13, 12.
    ASSERT_EQ(back.frames[0].agents.size(), static_cast<std::size_t>(kM));
    EXPECT_EQ(back.frames[0].agents[0].id, 14u);
    EXPECT_EQ(back.frames[0].agents[2].id, 12u);
    EXPECT_FLOAT_EQ(back.frames[0].agents[0].speed, 7.f);
    EXPECT_EQ(back.frames[0].agents[0].cls, core::AgentClass::kCar);
    EXPECT_EQ(back.frames[0].agents[1].cls, core::AgentClass::kPedestrian);
  }
  expectSame(val, r.sequence(io::Split::kVal, 0));

  const io::SampleBatch b = r.read(io::Split::kTrain, 1, 2);
  EXPECT_EQ(b.count, 2u);
  EXPECT_EQ(b.eogm.size(), 2u * 20 * 2 * 12 * 16);
  EXPECT_EQ(b.smgm.size(), 2u * 20 * 12 * 16);
  EXPECT_EQ(b.agents.size(), 2u * 20 * kM * 8);
  EXPECT_EQ(b.agents_valid.size(), 2u * 20 * kM);
  EXPECT_EQ(b.ego_pose.size(), 2u * 20 * 3);
  EXPECT_EQ(b.scenario, (std::vector<std::string>{train[1].scenario, train[2].scenario}));
  EXPECT_EQ(b.start_step, (std::vector<std::int32_t>{10, 20}));
  // Channel 0 of frame 0 of sample 0 is m(O) of train[1] frame 0.
  EXPECT_EQ(b.eogm[5], train[1].frames[0].eogm.occ[5]);
  EXPECT_EQ(b.eogm[12 * 16 + 5], train[1].frames[0].eogm.free[5]);

  const io::SampleBatch picked = r.readIndices(io::Split::kTrain, {2, 0}, io::kFieldSmgm | io::kFieldMeta);
  EXPECT_TRUE(picked.eogm.empty());
  EXPECT_EQ(picked.run_seed, (std::vector<std::uint64_t>{3, 1}));
  EXPECT_EQ(picked.smgm[7], train[2].frames[0].smgm.ids[7]);
  EXPECT_THROW(r.read(io::Split::kTrain, 2, 2), core::Error);
  EXPECT_THROW(r.readIndices(io::Split::kVal, {1}), core::Error);
}

TEST(Dataset, AgentRowsUnpackToThePackedRecord) {
  core::AgentRecord a;
  a.id = 4711;
  a.cls = core::AgentClass::kPedestrian;
  a.x = -3.25f;
  a.y = 7.5f;
  a.yaw = 1.25f;
  a.length = 0.6f;
  a.width = 0.5f;
  a.speed = 1.4f;
  std::array<float, io::kAgentFields> row{};
  io::packAgent(a, row.data());
  const core::AgentRecord b = io::unpackAgent(row.data());
  EXPECT_EQ(b.id, a.id);
  EXPECT_EQ(b.cls, a.cls);
  EXPECT_EQ(b.x, a.x);
  EXPECT_EQ(b.y, a.y);
  EXPECT_EQ(b.yaw, a.yaw);
  EXPECT_EQ(b.length, a.length);
  EXPECT_EQ(b.width, a.width);
  EXPECT_EQ(b.speed, a.speed);
}

TEST(Dataset, FileDtypesAndChunking) {
  const fs::path p = tmp("dtypes.h5");
  {
    io::DatasetWriter w(p, attrs());
    w.append(io::Split::kTest, makeSequence(9, 0));
    w.close();
  }
  H5::H5File f = io::h5::openFile(p);
  const H5::DataSet e = f.openDataSet("test/eogm");
  EXPECT_EQ(io::h5::dimsOf(e), (io::h5::Dims{1, 20, 2, 12, 16}));
  EXPECT_EQ(e.getDataType(), H5::PredType::NATIVE_FLOAT);
  EXPECT_EQ(f.openDataSet("test/smgm").getDataType(), H5::PredType::NATIVE_UINT8);
  EXPECT_EQ(f.openDataSet("test/ego_pose").getDataType(), H5::PredType::NATIVE_DOUBLE);
  EXPECT_EQ(io::h5::dimsOf(f.openDataSet("test/agents")), (io::h5::Dims{1, 20, kM, 8}));
  const H5::DSetCreatPropList pl = e.getCreatePlist();
  hsize_t chunk[5];
  ASSERT_EQ(pl.getChunk(5, chunk), 5);
  EXPECT_EQ(chunk[0], 1u);
  EXPECT_EQ(chunk[1], 20u);
  EXPECT_GE(pl.getNfilters(), 2);  // shuffle + deflate
}

TEST(Dataset, EncodedAndCopiedChunksEqualPlainAppends) {
  const fs::path a = tmp("plain.h5"), b = tmp("encoded.h5"), c = tmp("copied.h5");
  std::vector<core::Sequence> seqs = {makeSequence(5, 0), makeSequence(6, 3), makeSequence(7, 8, 1)};
  {
    io::DatasetWriter w(a, attrs());
    for (const auto& s : seqs) w.append(io::Split::kVal, s);
    w.close();
  }
  {
    io::DatasetWriter w(b, attrs());
    for (const auto& s : seqs) {
      const auto bytes = io::encodeSequence(s, kGrid, kM).serialize();
      w.appendEncoded(io::Split::kVal, io::EncodedSequence::deserialize(bytes.data(), bytes.size()));
    }
    w.close();
  }
  {
    io::DatasetReader src(b);
    io::DatasetWriter w(c, attrs(), 1);
    w.copyFrom(src, io::Split::kVal, 1, 2, io::Split::kVal);
    w.copyFrom(src, io::Split::kVal, 0, 1, io::Split::kVal);
    w.close();
  }
  EXPECT_EQ(io::datasetContentHash(a), io::datasetContentHash(b));
  io::DatasetReader rc(c);
  expectSame(seqs[1], rc.sequence(io::Split::kVal, 0));
  expectSame(seqs[0], rc.sequence(io::Split::kVal, 2));
  // Encoded with another deflate level: refused (chunks would not match the file's filters).
  io::DatasetWriter w(tmp("mismatch.h5"), attrs(), 6);
  EXPECT_THROW(w.appendEncoded(io::Split::kTrain, io::encodeSequence(seqs[0], kGrid, kM, 4)), core::Error);
}

TEST(Dataset, WindowEncoderEqualsPlainAppendsAtEveryLevel) {
  // One run of 34 frames, windows every 7 frames (overlapping): each frame's grids are
  // compressed once, the windows are assembled from the segments.
  std::vector<core::Frame> run;
  for (int k = 0; k < 2; ++k) {
    for (auto& f : makeSequence(40 + static_cast<std::uint64_t>(k), 20 * k, 3 + 5 * k).frames) run.push_back(f);
  }
  run.resize(34);
  for (int i = 0; i < 34; ++i) {
    run[static_cast<std::size_t>(i)].step = i;
    // Smooth regions too (long matches), as real grids have.
    if (i % 3 == 0)
      std::fill(run[static_cast<std::size_t>(i)].eogm.occ.begin(),
                run[static_cast<std::size_t>(i)].eogm.occ.begin() + 100, 0.25f);
  }
  const std::vector<int> starts = {0, 7, 14};
  for (int level : {0, 1, 4, 9}) {
    const fs::path a = tmp("win-plain-" + std::to_string(level) + ".h5"),
                   b = tmp("win-enc-" + std::to_string(level) + ".h5");
    std::vector<core::Sequence> seqs;
    for (int s0 : starts) {
      core::Sequence q;
      q.scenario = "run";
      q.run_seed = 99;
      q.start_step = s0;
      q.frames.assign(run.begin() + s0, run.begin() + s0 + 20);
      seqs.push_back(q);
    }
    {
      io::DatasetWriter w(a, attrs(), level);
      for (const auto& q : seqs) w.append(io::Split::kTrain, q);
      w.close();
    }
    {
      io::DatasetWriter w(b, attrs(), level);
      io::WindowEncoder enc(kGrid, kM, level);
      std::size_t next = 0;
      for (int i = 0; i < 34; ++i) {
        enc.addFrame(run[static_cast<std::size_t>(i)]);
        if (next < starts.size() && i + 1 == starts[next] + 20) {
          const auto bytes = enc.window("run", 99, starts[next]).serialize();
          w.appendEncoded(io::Split::kTrain, io::EncodedSequence::deserialize(bytes.data(), bytes.size()));
          ++next;
        }
      }
      EXPECT_EQ(next, starts.size());
      EXPECT_EQ(enc.frames(), 34u);
      w.close();
    }
    EXPECT_EQ(io::datasetContentHash(a), io::datasetContentHash(b)) << "deflate " << level;
    io::DatasetReader r(b);
    for (std::size_t i = 0; i < starts.size(); ++i) expectSame(seqs[i], r.sequence(io::Split::kTrain, i));
  }
  // Too few frames for a window, wrong grid: clear errors.
  io::WindowEncoder enc(kGrid, kM);
  enc.addFrame(run[0]);
  EXPECT_THROW(enc.window("run", 1, 0), core::Error);
  core::Frame bad = run[1];
  bad.dynamic_mask.pop_back();
  EXPECT_THROW(enc.addFrame(bad), core::Error);
}

TEST(Dataset, EncodedWithoutCompressionEqualsPlainAppends) {
  // deflate 0: the datasets have no filters, so pre-encoded chunks must be the plain bytes.
  const fs::path a = tmp("raw-plain.h5"), b = tmp("raw-enc.h5");
  const auto s = makeSequence(12, 4);
  {
    io::DatasetWriter w(a, attrs(), 0);
    w.append(io::Split::kTest, s);
    w.close();
  }
  {
    io::DatasetWriter w(b, attrs(), 0);
    w.appendEncoded(io::Split::kTest, io::encodeSequence(s, kGrid, kM, 0));
    w.close();
  }
  EXPECT_EQ(io::datasetContentHash(a), io::datasetContentHash(b));
  expectSame(s, io::DatasetReader(b).sequence(io::Split::kTest, 0));
}

TEST(Dataset, ContentHashIgnoresStorageButNotValues) {
  const fs::path a = tmp("h1.h5"), b = tmp("h2.h5"), c = tmp("h3.h5");
  const auto s = makeSequence(11, 0);
  auto s2 = s;
  s2.frames[7].eogm.occ[3] += 0.125f;
  for (const auto& [p, level, seq] : {std::tuple{a, 1, s}, std::tuple{b, 9, s}, std::tuple{c, 4, s2}}) {
    auto at = attrs();
    if (p == b) at.provenance = R"({"ogmsim":"another build"})";
    io::DatasetWriter w(p, at, level);
    w.append(io::Split::kTrain, seq);
    w.close();
  }
  EXPECT_EQ(io::datasetContentHash(a), io::datasetContentHash(b));
  EXPECT_NE(io::datasetContentHash(a), io::datasetContentHash(c));
  EXPECT_EQ(io::datasetContentHash(a).size(), 64u);
}

TEST(Dataset, BadInputIsAClearError) {
  // Wrong grid size.
  io::DatasetWriter w(tmp("bad.h5"), attrs());
  core::Sequence s = makeSequence(1, 0);
  s.frames[3].smgm.ids.pop_back();
  EXPECT_THROW(w.append(io::Split::kTrain, s), core::Error);
  s.frames.pop_back();
  EXPECT_THROW(w.append(io::Split::kTrain, s), core::Error);
  // Foreign HDF5 and non-HDF5 files.
  const fs::path foreign = tmp("foreign.h5");
  {
    auto f = io::h5::createFile(foreign);
    std::vector<float> x = {1, 2};
    io::h5::writeArray(f, "x", x.data(), {2});
  }
  try {
    io::DatasetReader r(foreign);
    FAIL() << "foreign file accepted";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("not an ogmsim dataset"), std::string::npos) << e.what();
  }
  const fs::path junk = tmp("junk.h5");
  std::ofstream(junk) << "not hdf5";
  EXPECT_THROW(io::DatasetReader{junk}, core::Error);
  EXPECT_THROW(io::DatasetReader{tmp("missing.h5")}, core::Error);
  EXPECT_THROW(io::DatasetWriter(fs::path("/nonexistent-dir/x.h5"), attrs()), core::Error);
  EXPECT_THROW(io::splitFromName("training"), core::Error);
  EXPECT_EQ(io::splitFromName("val"), io::Split::kVal);
}

TEST(Dataset, ReadableWithH5py) {
  const std::string py = SYSTEM_PYTHON3;
  if (py.empty() || system2(py + " -c 'import h5py' 2>/dev/null") != 0) {
    GTEST_SKIP() << "Debian's python3-h5py is not installed (scripts/setup installs it)";
  }
  const fs::path p = tmp("h5py.h5");
  const auto s = makeSequence(21, 40);
  {
    io::DatasetWriter w(p, attrs());
    w.append(io::Split::kTrain, s);
    w.appendEncoded(io::Split::kTrain, io::encodeSequence(makeSequence(22, 50), kGrid, kM));
    w.append(io::Split::kTest, makeSequence(23, 0));
    w.close();
  }
  const fs::path script = tmp("check.py");
  std::ofstream(script) << R"PY(
import sys, json, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
assert sorted(k for k in f.keys()) == ["test", "train", "val"], list(f.keys())
H, W, M = 12, 16, 3
assert f.attrs["grid_rows"] == H and f.attrs["grid_cols"] == W and f.attrs["max_agents"] == M
assert f.attrs["sensor_preset"] == "waymo-top"
json.loads(f.attrs["label_map"]); json.loads(f.attrs["provenance"])
expect = {"eogm": ("float32", (20, 2, H, W)), "smgm": ("uint8", (20, H, W)), "dynamic_mask": ("uint8", (20, H, W)),
          "ego_pose": ("float64", (20, 3)), "agents": ("float32", (20, M, 8)), "agents_valid": ("uint8", (20, M))}
for split, n in (("train", 2), ("val", 0), ("test", 1)):
    g = f[split]
    for name, (dt, shape) in expect.items():
        d = g[name]
        assert d.dtype == np.dtype(dt), (split, name, d.dtype)
        assert d.shape == (n,) + shape, (split, name, d.shape)
        assert d.chunks[0] == 1 and d.compression == "gzip", (name, d.chunks, d.compression)
    assert g["scenario"].shape == (n,) and g["run_seed"].shape == (n,) and g["start_step"].shape == (n,)
e = f["train/eogm"][...]
assert (e >= 0).all() and (e <= 1).all() and (e.sum(axis=2) <= 1 + 1e-6).all()
print(repr(float(e[0, 3, 0, 2, 5])), repr(float(e[0, 3, 1, 2, 5])), int(f["train/smgm"][1, 0, 4, 7]),
      f["train/scenario"].asstr()[0], int(f["train/run_seed"][1]), int(f["train/start_step"][0]),
      int(f["train/agents"][0, 0, 0, 0]), int(f["train/agents_valid"][0, 0].sum()))
)PY";
  const std::string cmd = py + " " + script.string() + " " + p.string() + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  ASSERT_EQ(pclose(pipe), 0) << out;
  const auto s2 = makeSequence(22, 50);
  const std::size_t cell = kGrid.index(2, 5);
  // Python's repr prints the shortest round-trip form; compare numerically via re-parse.
  double o = 0, fr = 0;
  int smgm = 0, seed = 0, step = 0, id = 0, nvalid = 0;
  char scen[64] = {0};
  ASSERT_EQ(std::sscanf(out.c_str(), "%lf %lf %d %63s %d %d %d %d", &o, &fr, &smgm, scen, &seed, &step, &id, &nvalid),
            8)
      << out;
  EXPECT_EQ(float(o), s.frames[3].eogm.occ[cell]);
  EXPECT_EQ(float(fr), s.frames[3].eogm.free[cell]);
  EXPECT_EQ(smgm, int(s2.frames[0].smgm.ids[kGrid.index(4, 7)]));
  EXPECT_EQ(std::string(scen), s.scenario);
  EXPECT_EQ(seed, 22);
  EXPECT_EQ(step, 40);
  EXPECT_EQ(id, 14);
  EXPECT_EQ(nvalid, 3);
}

TEST(Hash, Sha256KnownVectors) {
  EXPECT_EQ(io::sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(io::sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  std::string million(1000000, 'a');
  EXPECT_EQ(io::sha256Hex(million), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  io::Sha256 h;
  h.update("ab");
  h.update("c");
  EXPECT_EQ(h.hex(), io::sha256Hex("abc"));
}
