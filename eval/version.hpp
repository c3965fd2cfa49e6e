#pragma once
#include <optional>
#include <string>
namespace ogm::eval {
/// Mesa's GL version string from a 1x1 OSMesa context, e.g. "4.5 (Compatibility
/// Profile) Mesa 22.3.6"; std::nullopt when no OSMesa context can be made.
std::optional<std::string> mesaVersion();
}  // namespace ogm::eval
