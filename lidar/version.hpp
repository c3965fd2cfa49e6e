#pragma once
#include <string>
namespace ogm::lidar {
/// The Embree version compiled against, e.g. "3.13.5".
std::string embreeVersion();
}  // namespace ogm::lidar
