// End-to-end: `ogmsim simulate` and `ogmsim validate` on the real binary (scenario files,
// a hand-written .sumocfg, bad input).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/support/shell.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kSource(OGM_SOURCE_DIR);

struct Run {
  int code = -1;
  std::string out, err;
};

using ogm_test::slurp;

struct Tmp {
  fs::path path = fs::temp_directory_path() / ("ogm-cmd-simulate-" + std::to_string(::getpid()));
  Tmp() { fs::create_directories(path); }
  ~Tmp() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name) << text;
    return path / name;
  }
};

Run ogmsim(const std::string& args, const fs::path& tmp) {
  const fs::path out = tmp / "stdout.txt", err = tmp / "stderr.txt";
  const std::string cmd = std::string(OGMSIM_BIN) + " " + args + " >" + out.string() + " 2>" + err.string();
  const int st = std::system(cmd.c_str());
  Run r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

/// Lines on stderr that are not log lines ("[HH:MM:SS] level ...").
int messageLines(const std::string& err) {
  std::istringstream in(err);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) n += !line.empty() && line.front() != '[';
  return n;
}

/// Exit 2, one message line naming each of `needles`, no DIR.
void expectBadInput(const Run& r, const fs::path& dir, std::initializer_list<const char*> needles) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(messageLines(r.err), 1) << r.err;
  for (const char* n : needles) EXPECT_NE(r.err.find(n), std::string::npos) << "missing '" << n << "' in: " << r.err;
  EXPECT_FALSE(fs::exists(dir)) << dir;
  // No half-written temporary folder beside DIR either.
  for (const auto& e : fs::directory_iterator(dir.parent_path())) {
    EXPECT_EQ(e.path().filename().string().find(dir.filename().string() + ".tmp"), std::string::npos) << e.path();
  }
}

}  // namespace

TEST(CmdSimulate, DeterministicTracksAndSummary) {
  Tmp t;
  const std::string scen = (kSource / "scenarios" / "intersection.yaml").string();
  auto a = ogmsim("simulate " + scen + " --out " + (t.path / "a").string() + " --frames 20", t.path);
  ASSERT_EQ(a.code, 0) << a.err;
  auto b = ogmsim("simulate " + scen + " --out " + (t.path / "b").string() + " --frames 20", t.path);
  ASSERT_EQ(b.code, 0) << b.err;
  auto c = ogmsim("simulate " + scen + " --out " + (t.path / "c").string() + " --frames 20 --seed 8", t.path);
  ASSERT_EQ(c.code, 0) << c.err;
  const std::string ta = slurp(t.path / "a" / "tracks.csv");
  EXPECT_EQ(ta.rfind("step,time,id,class,x,y,z,yaw,length,width,height,speed,is_ego\n", 0), 0u);
  EXPECT_EQ(ta, slurp(t.path / "b" / "tracks.csv"));
  EXPECT_NE(ta, slurp(t.path / "c" / "tracks.csv"));
  const std::string s = slurp(t.path / "a" / "summary.json");
  for (const char* k : {"\"frames\": 20", "\"ego_id\": \"ego\"", "\"agents_per_class\"", "\"timing_ms\"",
                        "\"sim_step\"", "\"provenance\"", "\"config\""}) {
    EXPECT_NE(s.find(k), std::string::npos) << k;
  }
}

TEST(CmdSimulate, HandWrittenSumocfgRunsUnchanged) {
  Tmp t;
  const std::string net = (t.path / "city.net.xml").string();
  ASSERT_EQ(std::system(("netgenerate --grid --grid.number 3 --grid.length 80 --grid.attach-length 40 "
                         "--sidewalks.guess --xml-validation never -o " +
                         net + " >/dev/null 2>&1")
                            .c_str()),
            0);
  t.write("city.rou.xml", R"(<routes>
    <vType id="car" vClass="passenger" length="4.5" maxSpeed="15"/>
    <vType id="van" vClass="delivery" length="6.0" width="2.0" height="2.5"/>
    <vType id="bike" vClass="bicycle"/>
    <flow id="east" type="car" begin="10" end="300" period="4" from="left1A1" to="C1right1"/>
    <flow id="north" type="van" begin="10" end="300" period="9" from="bottom0A0" to="A2top0"/>
    <flow id="cyclists" type="bike" begin="10" end="300" period="12" from="top1B2" to="B0bottom1"/>
    <person id="walker" depart="10.5"><walk from="A0A1" to="B1B2"/></person>
</routes>
)");
  t.write("city.poly.xml", R"(<additional>
    <poly id="hall" type="building" color="200,0,0" fill="1" shape="20,20 60,20 60,60 20,60"/>
</additional>
)");
  const auto cfg = t.write("city.sumocfg", R"(<?xml version="1.0" encoding="UTF-8"?>
<configuration>
    <input>
        <net-file value="city.net.xml"/>
        <route-files value="city.rou.xml"/>
        <additional-files value="city.poly.xml"/>
    </input>
    <time>
        <begin value="10"/>
        <end value="1000"/>
        <step-length value="0.5"/>
    </time>
</configuration>
)");
  const std::string before = slurp(cfg);
  auto r =
      ogmsim("simulate " + cfg.string() + " --out " + (t.path / "run").string() + " --ego auto --frames 60", t.path);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("step-length"), std::string::npos) << r.err;  // warned, stepped at 0.1 s anyway
  EXPECT_EQ(slurp(cfg), before);
  const std::string tracks = slurp(t.path / "run" / "tracks.csv");
  std::istringstream in(tracks);
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  EXPECT_GE(std::stod(line.substr(line.find(',') + 1)), 10.0) << line;  // from the file's begin time
  EXPECT_NE(tracks.find(",1\n"), std::string::npos);                    // an ego row
  EXPECT_NE(tracks.find(",bicyclist,"), std::string::npos);
  const std::string s = slurp(t.path / "run" / "summary.json");
  EXPECT_NE(s.find("\"frames\": 60"), std::string::npos);
  EXPECT_NE(s.find("\"ego_id\": \"east."), std::string::npos) << s;  // auto: a passenger car
  // By id, and 0.1 s steps: consecutive frames 0.1 s apart.
  r = ogmsim("simulate " + cfg.string() + " --out " + (t.path / "byid").string() + " --ego east.2 --frames 20", t.path);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(slurp(t.path / "byid" / "summary.json").find("\"ego_id\": \"east.2\""), std::string::npos);
  const std::string t2 = slurp(t.path / "byid" / "tracks.csv");
  EXPECT_NE(t2.find("\n0,"), std::string::npos);
  EXPECT_NE(t2.find("\n19,"), std::string::npos);
}

// Bad input: one clear line on stderr, exit 2, no DIR (one test per case, so they run in parallel).
class CmdSimulateBadInput : public ::testing::Test {
 protected:
  void SetUp() override { fs::create_directories(dir.parent_path()); }
  void check(const std::string& scenario_and_flags, std::initializer_list<const char*> needles) {
    expectBadInput(ogmsim("simulate " + scenario_and_flags + " --out " + dir.string(), t.path), dir, needles);
  }
  Tmp t;
  fs::path dir = t.path / "out" / "run";
  const std::string assets = (kSource / "assets" / "networks").string();
  const std::string scen = (kSource / "scenarios" / "intersection.yaml").string();
};

TEST_F(CmdSimulateBadInput, UnknownKeyNamesKeyFileAndLine) {
  auto f = t.write("typo.yaml", "name: typo\nnetwork:\n  type: grid\ndemand:\n  flows:\n    - {class: car, rat: 5}\n");
  check(f.string(), {"rat", "typo.yaml:6"});
}

TEST_F(CmdSimulateBadInput, MissingNetworkFile) {
  auto f = t.write("nonet.yaml", "network: {type: file, file: gone.net.xml}\ndemand: {flows: [{class: car}]}\n");
  check(f.string(), {"gone.net.xml", "nonet.yaml:1"});
}

TEST_F(CmdSimulateBadInput, MalformedNetworkGivesSumosErrorOnOneLine) {
  t.write("broken.net.xml", "<net version=\"1.9\">\n  <edge id=\"a\" from=\"x\">\n");
  auto f = t.write("broken.yaml", "network: {type: file, file: broken.net.xml}\ndemand: {flows: [{class: car}]}\n");
  check(f.string(), {"SUMO", "broken.net.xml"});
}

TEST_F(CmdSimulateBadInput, MalformedPlainNetworkGivesNetconvertsError) {
  t.write("bad.nod.xml", "<nodes><node id=\"a\" x=\"0\"/></nodes>\n");
  auto f = t.write("badplain.yaml", "network: {type: plain, nodes: bad.nod.xml, edges: " + assets +
                                        "/intersection.edg.xml}\ndemand: {flows: [{class: car}]}\n");
  check(f.string(), {"netconvert"});
}

TEST_F(CmdSimulateBadInput, UnknownEgoListsCandidates) {
  check(scen + " --ego ghost", {"ghost", "does not exist", "car."});
}

TEST_F(CmdSimulateBadInput, EgoLeavingBeforeTheFrames) {
  check(scen + " --frames 3000", {"left the simulation", "3000"});
}

TEST_F(CmdSimulateBadInput, SumoRejectsAnOption) {
  auto f = t.write("opt.yaml", "network: {type: plain, nodes: " + assets + "/intersection.nod.xml, edges: " + assets +
                                   "/intersection.edg.xml}\ndemand: {flows: [{class: car}]}\n"
                                   "sumo_args: [--no-such-option, x]\n");
  check(f.string(), {"SUMO", "no-such-option"});
}

TEST_F(CmdSimulateBadInput, RenderWithoutOSMesa) {
  ::setenv("OGM_OSMESA_LIBRARY", "/nonexistent/libOSMesa.so", 1);  // inherited by the child
  check(scen + " --frames 2 --render", {"OSMesa"});
  ::unsetenv("OGM_OSMESA_LIBRARY");
}

TEST_F(CmdSimulateBadInput, MissingScenario) { check((t.path / "nope.yaml").string(), {"nope.yaml"}); }

TEST(CmdValidate, BundledScenariosAreValidAndErrorsAreReported) {
  Tmp t;
  std::string files;
  for (const char* s :
       {"arterial", "intersection", "urban_grid", "roundabout", "bus_truck_intersection", "highway_merge"}) {
    files += " " + (kSource / "scenarios" / (std::string(s) + ".yaml")).string();
  }
  auto r = ogmsim("validate" + files, t.path);
  EXPECT_EQ(r.code, 0) << r.err;
  int ok = 0;
  for (std::size_t p = r.out.find(": ok"); p != std::string::npos; p = r.out.find(": ok", p + 1)) ++ok;
  EXPECT_EQ(ok, 6) << r.out;
  const auto bad = t.write("bad.yaml", "network: {type: grid}\ndemand: {flows: [{class: car}]}\nwarmpu: 3\n");
  r = ogmsim("validate " + bad.string(), t.path);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("warmpu"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad.yaml:3"), std::string::npos) << r.err;
  // a referenced grid file is parsed too, without running the scenario
  t.write("grid.yaml", "fusion: {alpha: 2}\n");
  const auto bad_grid =
      t.write("bad_grid.yaml", "network: {type: grid}\ndemand: {flows: [{class: car}]}\ngrid: grid.yaml\n");
  r = ogmsim("validate " + bad_grid.string(), t.path);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("key 'grid'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("alpha"), std::string::npos) << r.err;
}
