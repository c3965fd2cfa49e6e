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

double conv1x1GemmSeconds(int c, int s) {
  torch::NoGradGuard ng;
  const auto x = torch::rand({1, c, s, s}), w = torch::rand({c, c, 1, 1});
  auto y = torch::conv2d(x, w);  // warm-up (oneDNN primitive creation)
  const auto t0 = std::chrono::steady_clock::now();
  y = torch::conv2d(x, w);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return secs + 0.0 * y[0][0][0][0].item<double>();
}
}  // namespace ogm::model
