#include "predictor/model/perf.hpp"

#include <torch/torch.h>

#include <chrono>

namespace ogm::model {
double sgemmSeconds(int n) {
  torch::NoGradGuard ng;
  const auto a = torch::rand({n, n}), b = torch::rand({n, n});
  auto c = torch::mm(a, b);  // warm-up
  const auto t0 = std::chrono::steady_clock::now();
  c = torch::mm(a, b);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s + 0.0 * c[0][0].item<double>();
}
}  // namespace ogm::model
