#include "eval/version.hpp"

#include <GL/osmesa.h>

#include <memory>
#include <vector>

namespace ogm::eval {
namespace {
struct ContextDeleter {
  void operator()(osmesa_context* c) const { OSMesaDestroyContext(c); }
};
}  // namespace

std::optional<std::string> mesaVersion() {
  // GL entry points are fetched through OSMesaGetProcAddress: libsumocpp drags GLVND's
  // libGL into the link, and plain gl* calls would resolve there (DESIGN.md, the trap).
  std::unique_ptr<osmesa_context, ContextDeleter> ctx(OSMesaCreateContextExt(OSMESA_RGBA, 16, 0, 0, nullptr));
  if (!ctx) return std::nullopt;
  std::vector<unsigned char> buf(4);
  if (!OSMesaMakeCurrent(ctx.get(), buf.data(), 0x1401 /*GL_UNSIGNED_BYTE*/, 1, 1)) return std::nullopt;
  using GetString = const unsigned char* (*)(unsigned int);
  auto get = reinterpret_cast<GetString>(OSMesaGetProcAddress("glGetString"));
  if (!get) return std::nullopt;
  const unsigned char* v = get(0x1F02 /*GL_VERSION*/);
  std::optional<std::string> out;
  if (v) out = reinterpret_cast<const char*>(v);
  OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
  return out;
}
}  // namespace ogm::eval
