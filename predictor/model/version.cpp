#include "predictor/model/version.hpp"

#include <torch/torch.h>
#include <torch/version.h>

#include <thread>

namespace ogm::model {
std::string torchVersion() {
  std::string v = TORCH_VERSION;
  if (torch::cuda::is_available()) v += "+cuda";
  return v;
}
void setThreads(int n) {
  if (n <= 0) n = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  torch::set_num_threads(n);
}
}  // namespace ogm::model
