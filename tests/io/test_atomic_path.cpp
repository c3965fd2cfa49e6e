#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <string>

#include "core/error.hpp"
#include "io/atomic.hpp"

using namespace ogm;
namespace fs = std::filesystem;

TEST(AtomicPath, OnlyCommittedOutputAppears) {
  const fs::path dir = fs::temp_directory_path() / "ogm_test_atomic";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path target = dir / "out.txt";
  {
    io::AtomicPath a(target);
    std::ofstream(a.tmp()) << "half";
  }
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(fs::is_empty(dir));
  {
    io::AtomicPath a(target);
    std::ofstream(a.tmp()) << "done";
    a.commit();
  }
  EXPECT_TRUE(fs::exists(target));
  const fs::path out_dir = dir / "run";
  {
    io::AtomicPath a(out_dir);
    fs::create_directories(a.tmp());
    std::ofstream(a.tmp() / "x") << "1";
    a.commit();
  }
  EXPECT_TRUE(fs::exists(out_dir / "x"));
  EXPECT_THROW(io::AtomicPath("/nonexistent-dir/x.txt"), core::Error);
}

TEST(AtomicPath, WriteFileAtomicReplacesTheWholeFileOrNamesItWhenItCannot) {
  const fs::path dir = fs::temp_directory_path() / ("ogm_test_atomic_write_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path target = dir / "report.json";
  io::writeFileAtomic(target, "a much longer first version\n");
  const std::string bytes("second\0version\n", 15);  // binary-safe: the NUL is kept
  io::writeFileAtomic(target, bytes);
  std::ifstream in(target, std::ios::binary);
  const std::string back((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(back, bytes);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);  // no temporary left
  try {
    io::writeFileAtomic(dir / "missing" / "x.txt", "x");
    FAIL() << "no exception";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
