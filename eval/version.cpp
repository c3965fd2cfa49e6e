#include "eval/version.hpp"

#include "core/error.hpp"
#include "eval/render.hpp"

namespace ogm::eval {

std::optional<std::string> mesaVersion() {
  // Through the Renderer: libOSMesa is loaded at run time and every GL entry point comes
  // from OSMesaGetProcAddress (libsumocpp drags GLVND's libGL into the link; DESIGN.md).
  try {
    Renderer r;
    return r.glVersion();
  } catch (const core::Error&) {
    return std::nullopt;
  }
}

}  // namespace ogm::eval
