#pragma once
// SHA-256 (FIPS 180-4) for content hashes: scenario files, datasets, checkpoints.
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace ogm::io {

/// Incremental SHA-256. update() any number of times, then hex() or digest() once.
class Sha256 {
 public:
  Sha256();
  void update(const void* data, std::size_t bytes);
  void update(std::string_view s) { update(s.data(), s.size()); }
  /// Length-prefixed string (so "ab"+"c" and "a"+"bc" hash differently).
  void updateField(std::string_view s);
  template <typename T>
  void updateValue(const T& v) {
    update(&v, sizeof(T));
  }
  std::array<std::uint8_t, 32> digest();
  std::string hex();  ///< 64 lowercase hex digits

 private:
  void block(const std::uint8_t* p);
  std::array<std::uint32_t, 8> h_;
  std::array<std::uint8_t, 64> buf_{};
  std::size_t buf_len_ = 0;
  std::uint64_t total_ = 0;
  bool done_ = false;
};

/// SHA-256 of a string, hex.
std::string sha256Hex(std::string_view data);
/// SHA-256 of a file's bytes, hex; throws core::Error naming the file if unreadable.
std::string sha256File(const std::filesystem::path& file);

}  // namespace ogm::io
