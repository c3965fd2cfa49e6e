#include "lidar/version.hpp"

#include <embree3/rtcore.h>

namespace ogm::lidar {
std::string embreeVersion() { return RTC_VERSION_STRING; }
}  // namespace ogm::lidar
