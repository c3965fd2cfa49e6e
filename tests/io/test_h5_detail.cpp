#include <gtest/gtest.h>

#include <fstream>

#include "io/h5_detail.hpp"

using namespace ogm;
namespace fs = std::filesystem;

TEST(H5Detail, ArraysRowsStringsAttributesRoundTrip) {
  const fs::path p = fs::temp_directory_path() / "ogm_test_h5_detail.h5";
  {
    auto f = io::h5::createFile(p);
    std::vector<float> a = {1, 2, 3, 4, 5, 6};
    io::h5::writeArray(f, "a", a.data(), {2, 3}, {1, 3});
    auto ds = io::h5::createExtendible<std::uint8_t>(f, "rows", {2}, {1, 2});
    std::vector<std::uint8_t> r1 = {1, 2}, r2 = {3, 4, 5, 6};
    io::h5::appendRows(ds, r1.data(), 1);
    io::h5::appendRows(ds, r2.data(), 2);
    auto s = io::h5::createExtendibleStrings(f, "names");
    io::h5::appendStrings(s, {"x", "yy"});
    io::h5::appendStrings(s, {"zzz"});
    io::h5::writeStringAttr(f, "note", "hello");
    io::h5::writeScalarAttr<std::int32_t>(f, "n", 7);
  }
  auto f = io::h5::openFile(p);
  io::h5::Dims d;
  auto a = io::h5::readArray<float>(f.openDataSet("a"), &d);
  EXPECT_EQ(d, (io::h5::Dims{2, 3}));
  EXPECT_FLOAT_EQ(a[5], 6.f);
  auto rows = io::h5::readRows<std::uint8_t>(f.openDataSet("rows"), 1, 2);
  EXPECT_EQ(rows, (std::vector<std::uint8_t>{3, 4, 5, 6}));
  EXPECT_THROW(io::h5::readRows<std::uint8_t>(f.openDataSet("rows"), 2, 2), core::Error);
  EXPECT_EQ(io::h5::readStrings(f.openDataSet("names")), (std::vector<std::string>{"x", "yy", "zzz"}));
  EXPECT_EQ(io::h5::readStringAttr(f, "note"), "hello");
  EXPECT_EQ(io::h5::readScalarAttr<std::int32_t>(f, "n"), 7);
}

TEST(H5Detail, ForeignAndMissingFilesAreClearErrors) {
  const fs::path p = fs::temp_directory_path() / "ogm_test_not_h5.h5";
  std::ofstream(p) << "plain text";
  EXPECT_THROW(io::h5::openFile(p), core::Error);
  EXPECT_THROW(io::h5::openFile("/nonexistent/x.h5"), core::Error);
}
