#pragma once
// Machine-peak reference for docs/PERFORMANCE.md: how close the PredNet convolutions
// run to what this CPU does on a large single-precision matrix product.
namespace ogm::model {
/// Seconds of one n x n x n SGEMM (torch::mm, float32, current thread count) after a
/// warm-up; FLOPs = 2 n^3.
double sgemmSeconds(int n);
}  // namespace ogm::model
namespace ogm::model {
/// Seconds of the same product run by the convolution library (oneDNN) the models use:
/// a 1 x 1 convolution of a [1, c, s, s] input with c output channels is a
/// (c x c) . (c x s^2) SGEMM; FLOPs = 2 c^2 s^2. It honours the Torch thread count,
/// which the BLAS behind torch::mm (OpenBLAS here, with its own threads) does not.
double conv1x1GemmSeconds(int c, int s);
}  // namespace ogm::model
