#include "io/atomic.hpp"

#include <unistd.h>

#include <atomic>
#include <fstream>
#include <system_error>

#include "core/error.hpp"

namespace ogm::io {
namespace fs = std::filesystem;

AtomicPath::AtomicPath(fs::path target) : target_(std::move(target)) {
  fs::path parent = target_.parent_path();
  if (parent.empty()) parent = ".";
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) {
    throw core::Error(target_.string() + ": output folder '" + parent.string() + "' does not exist");
  }
  if (::access(parent.c_str(), W_OK) != 0) {
    throw core::Error(target_.string() + ": output folder '" + parent.string() + "' is not writable");
  }
  static std::atomic<unsigned> counter{0};
  tmp_ = parent /
         ("." + target_.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
}

AtomicPath::~AtomicPath() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(tmp_, ec);
  }
}

void AtomicPath::commit() {
  std::error_code ec;
  if (fs::is_directory(target_, ec) && fs::is_directory(tmp_, ec)) fs::remove_all(target_, ec);
  fs::rename(tmp_, target_, ec);
  if (ec) throw core::Error(target_.string() + ": cannot move finished output into place: " + ec.message());
  committed_ = true;
}

void writeFileAtomic(const fs::path& file, std::string_view bytes) {
  AtomicPath ap(file);
  {
    std::ofstream o(ap.tmp(), std::ios::binary);
    o.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    o.flush();
    if (!o) throw core::Error(file.string() + ": cannot write (disk full or no permission?)");
  }
  ap.commit();
}

void ensureWritableDir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw core::Error(dir.string() + ": cannot create output folder" + (ec ? ": " + ec.message() : std::string()));
  }
  if (::access(dir.c_str(), W_OK) != 0) throw core::Error(dir.string() + ": output folder is not writable");
}

}  // namespace ogm::io
