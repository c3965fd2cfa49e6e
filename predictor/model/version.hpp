#pragma once
#include <string>
namespace ogm::model {
/// The linked LibTorch's version, e.g. "1.13.1", with "+cuda" when CUDA is available.
std::string torchVersion();
/// Set LibTorch's intra-op thread count (its default here is 1); n <= 0 = all cores.
void setThreads(int n);
}  // namespace ogm::model
