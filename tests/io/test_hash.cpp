#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "io/hash.hpp"

using namespace ogm;
namespace fs = std::filesystem;

// FIPS 180-4 / NIST CAVP known answers: the empty message, "abc" (one block), the
// 448-bit message (padding spills into a second block) and a million 'a's.
TEST(Sha256, KnownAnswers) {
  EXPECT_EQ(io::sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(io::sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(io::sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  io::Sha256 h;
  const std::string chunk(1000, 'a');
  for (int i = 0; i < 1000; ++i) h.update(chunk);
  EXPECT_EQ(h.hex(), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, IncrementalEqualsOneShotAndFieldsAreLengthPrefixed) {
  const std::string msg = "the same bytes in pieces of every size around the 64-byte block boundary, twice over";
  for (std::size_t cut = 0; cut <= msg.size(); ++cut) {
    io::Sha256 h;
    h.update(msg.substr(0, cut));
    h.update(msg.substr(cut));
    ASSERT_EQ(h.hex(), io::sha256Hex(msg)) << cut;
  }
  io::Sha256 a, b;
  a.updateField("ab");
  a.updateField("c");
  b.updateField("a");
  b.updateField("bc");
  EXPECT_NE(a.hex(), b.hex());
}

TEST(Sha256, FilesHashTheirBytesAndMissingFilesAreNamed) {
  const fs::path f = fs::temp_directory_path() / ("ogm_test_hash_" + std::to_string(::getpid()) + ".bin");
  std::ofstream(f, std::ios::binary) << "abc";
  EXPECT_EQ(io::sha256File(f), io::sha256Hex("abc"));
  fs::remove(f);
  try {
    io::sha256File(f);
    FAIL() << "no exception";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find(f.filename().string()), std::string::npos) << e.what();
  }
}
