#include <gtest/gtest.h>

#include <fstream>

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
