#pragma once
// Machine-peak reference for docs/PERFORMANCE.md: how close the PredNet convolutions
// run to what this CPU does on a large single-precision matrix product.
namespace ogm::model {
/// Seconds of one n x n x n SGEMM (torch::mm, float32, current thread count) after a
/// warm-up; FLOPs = 2 n^3.
double sgemmSeconds(int n);
}  // namespace ogm::model
