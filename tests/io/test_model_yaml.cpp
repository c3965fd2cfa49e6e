#include <gtest/gtest.h>

#include <fstream>

#include "core/error.hpp"
#include "io/model_yaml.hpp"
#include "tests/support/shell.hpp"

using namespace ogm;
namespace fs = std::filesystem;

namespace {
using ogm_test::writeTmp;
std::string errorOf(const fs::path& f) {
  return ogm_test::messageOf<core::Error>([&] { io::loadModelConfig(f); });
}
}  // namespace

TEST(ModelYaml, ShippedConfigsParse) {
  for (const char* n : {"paper", "cpu", "tiny"}) {
    const auto c = io::loadModelConfig(fs::path(OGM_SOURCE_DIR) / "predictor/configs" / (std::string(n) + ".yaml"));
    EXPECT_EQ(c.frames, 20) << n;
    EXPECT_EQ(c.extrap_start, 5) << n;
    EXPECT_EQ(c.occupancy.r_stack_sizes, c.occupancy.stack_sizes) << n;
  }
  const auto p = io::loadModelConfig(fs::path(OGM_SOURCE_DIR) / "predictor/configs/paper.yaml");
  EXPECT_EQ(p.occupancy.stack_sizes, (std::vector<int>{2, 48, 96, 192}));
  EXPECT_EQ(p.train.batch_size, 16);
  EXPECT_EQ(p.train.stage1.epochs, 80);
  EXPECT_EQ(p.train.stage1.lr_late_epoch, 75);
  EXPECT_EQ(p.occupancy.layer_loss_weights, (std::vector<float>{1, 0, 0, 0}));
  const auto c = io::loadModelConfig(fs::path(OGM_SOURCE_DIR) / "predictor/configs/cpu.yaml");
  EXPECT_EQ(c.train.stage1.epochs * c.train.stage1.samples_per_epoch, 10000);
  EXPECT_EQ(c.train.stage2.epochs * c.train.stage2.samples_per_epoch, 2500);
}

TEST(ModelYaml, DefaultsFollowStackSizes) {
  const auto f = writeTmp("ogm_model_yaml_defaults.yaml", "occupancy:\n  stack_sizes: [2, 4, 8]\n");
  const auto c = io::loadModelConfig(f);
  EXPECT_EQ(c.occupancy.r_stack_sizes, (std::vector<int>{2, 4, 8}));
  EXPECT_EQ(c.occupancy.a_filt_sizes.size(), 2u);
  EXPECT_EQ(c.occupancy.layer_loss_weights, (std::vector<float>{1, 0, 0}));
}

TEST(ModelYaml, ErrorsNameFileLineAndKey) {
  auto f = writeTmp("ogm_model_yaml_bad1.yaml", "train:\n  batch_size: 4\n  bogus: 1\n");
  auto m = errorOf(f);
  EXPECT_NE(m.find("bogus"), std::string::npos) << m;
  EXPECT_NE(m.find(":3:"), std::string::npos) << m;
  f = writeTmp("ogm_model_yaml_bad2.yaml", "occupancy:\n  stack_sizes: [2, 4]\n  r_stack_sizes: [2, 4, 8]\n");
  m = errorOf(f);
  EXPECT_NE(m.find("r_stack_sizes"), std::string::npos) << m;
  f = writeTmp("ogm_model_yaml_bad3.yaml", "occupancy:\n  stack_sizes: [3, 4]\n");
  EXPECT_NE(errorOf(f).find("2 input channels"), std::string::npos);
  f = writeTmp("ogm_model_yaml_bad4.yaml", "labels: seven\n");
  EXPECT_NE(errorOf(f).find("seven"), std::string::npos);
  f = writeTmp("ogm_model_yaml_bad5.yaml", "train:\n  batch_size: many\n");
  EXPECT_NE(errorOf(f).find("batch_size"), std::string::npos);
  f = writeTmp("ogm_model_yaml_bad6.yaml", "train:\n  min_dynamic_cells: -3\n");
  EXPECT_NE(errorOf(f).find("train.min_dynamic_cells must be >= 0, got -3"), std::string::npos);
  f = writeTmp("ogm_model_yaml_bad7.yaml", "occupancy:\n  semantic_input_init: ones\n");
  EXPECT_NE(errorOf(f).find("semantic_input_init must be 'glorot' or 'zero', got 'ones'"), std::string::npos);
}

TEST(ModelYaml, JsonRoundTrip) {
  const auto c = io::loadModelConfig(fs::path(OGM_SOURCE_DIR) / "predictor/configs/cpu.yaml");
  const auto j = io::toJson(c);
  EXPECT_EQ(io::toJson(io::modelConfigFromJson(j)), j);
  // train.min_dynamic_cells: written only when set, so older checkpoints' configs compare equal
  EXPECT_FALSE(j.at("train").contains("min_dynamic_cells"));
  auto d = c;
  d.train.min_dynamic_cells = 40;
  const auto jd = io::toJson(d);
  EXPECT_EQ(jd.at("train").at("min_dynamic_cells"), 40);
  EXPECT_EQ(io::modelConfigFromJson(jd).train.min_dynamic_cells, 40);
  const auto f = writeTmp("ogm_model_yaml_dyn.yaml", "train:\n  min_dynamic_cells: 25\n");
  EXPECT_EQ(io::loadModelConfig(f).train.min_dynamic_cells, 25);
  // occupancy.semantic_input_init: likewise written only when not the default
  EXPECT_FALSE(j.at("occupancy").contains("semantic_input_init"));
  auto z = c;
  z.occupancy.semantic_input_init = "zero";
  const auto jz = io::toJson(z);
  EXPECT_EQ(jz.at("occupancy").at("semantic_input_init"), "zero");
  EXPECT_EQ(io::modelConfigFromJson(jz).occupancy.semantic_input_init, "zero");
  const auto fz = writeTmp("ogm_model_yaml_zero.yaml", "occupancy:\n  semantic_input_init: zero\n");
  EXPECT_EQ(io::loadModelConfig(fz).occupancy.semantic_input_init, "zero");
}
