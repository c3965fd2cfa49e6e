// Test helper: writes the synthetic dataset the `tiny_model` CTest fixture trains on.
// Usage: make_tiny_dataset OUT.h5 [SIZE] [N_TRAIN N_VAL N_TEST]
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "tests/model/synthetic.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: make_tiny_dataset OUT.h5 [SIZE] [N_TRAIN N_VAL N_TEST]\n");
    return 2;
  }
  try {
    const int size = argc > 2 ? std::stoi(argv[2]) : 32;
    const std::size_t tr = argc > 5 ? std::stoul(argv[3]) : 24, va = argc > 5 ? std::stoul(argv[4]) : 6,
                      te = argc > 5 ? std::stoul(argv[5]) : 6;
    const std::filesystem::path out(argv[1]);
    if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
    ogm::test::writeSyntheticDataset(out, size, tr, va, te);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_tiny_dataset: %s\n", e.what());
    return 2;
  }
  return 0;
}
