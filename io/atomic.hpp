#pragma once
// Nothing half-written where a finished file is expected: write to a temporary name
// beside the target, then rename (atomic on one file system).
#include <filesystem>
#include <string_view>

namespace ogm::io {

/// A temporary path beside `target` that becomes `target` on commit(); removed on
/// destruction otherwise. Works for files and directories.
class AtomicPath {
 public:
  /// Throws core::Error if the parent folder is missing or not writable.
  explicit AtomicPath(std::filesystem::path target);
  ~AtomicPath();
  AtomicPath(const AtomicPath&) = delete;
  AtomicPath& operator=(const AtomicPath&) = delete;

  const std::filesystem::path& tmp() const { return tmp_; }
  const std::filesystem::path& target() const { return target_; }
  /// Rename tmp() to target(), replacing an existing target; throws core::Error on failure.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path tmp_;
  bool committed_ = false;
};

/// Write `bytes` to `file` through an AtomicPath: the file appears complete or not at all.
/// Throws core::Error "FILE: cannot write (...)" naming the file.
void writeFileAtomic(const std::filesystem::path& file, std::string_view bytes);

/// Throws core::Error naming the folder if `dir` cannot be created or written.
void ensureWritableDir(const std::filesystem::path& dir);

}  // namespace ogm::io
