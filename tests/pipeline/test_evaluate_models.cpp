#include <gtest/gtest.h>

#include <string>

#include "core/error.hpp"
#include "pipeline/evaluate_models.hpp"

using namespace ogm;

namespace {
std::string errorOf(const std::vector<std::pair<std::filesystem::path, std::string>>& models,
                    const std::vector<std::string>& inputs) {
  try {
    pipeline::planModelRuns(models, inputs);
  } catch (const core::Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(EvaluateModels, OursGetsARowPerSemanticInputAndOtherModelsOneRow) {
  const auto runs =
      pipeline::planModelRuns({{"m/ours.h5", "ours"}, {"m/prednet.h5", "prednet"}}, {"model", "persistence", "oracle"});
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[0].name, "ours");
  EXPECT_EQ(runs[0].source, "m/ours.h5");
  EXPECT_EQ(runs[1].name, "ours-persistence-semantics");
  EXPECT_EQ(runs[1].semantic_input, "persistence");
  EXPECT_EQ(runs[1].source, "m/ours.h5 (semantic input: persistence)");
  EXPECT_EQ(runs[2].name, "ours-oracle-semantics");
  EXPECT_EQ(runs[3].name, "prednet");
  EXPECT_EQ(runs[3].semantic_input, "model");
  // without "model", ours is scored with the other inputs only and prednet not at all
  const auto only = pipeline::planModelRuns({{"ours.h5", "ours"}, {"prednet.h5", "prednet"}}, {"oracle"});
  ASSERT_EQ(only.size(), 1u);
  EXPECT_EQ(only[0].name, "ours-oracle-semantics");
  EXPECT_TRUE(pipeline::planModelRuns({}, {"model"}).empty());
}

TEST(EvaluateModels, BadSemanticInputListsAreRefusedByName) {
  EXPECT_NE(errorOf({{"ours.h5", "ours"}}, {}).find("empty list"), std::string::npos);
  EXPECT_NE(errorOf({{"ours.h5", "ours"}}, {"model", "telepathy"}).find("telepathy"), std::string::npos);
  const std::string e = errorOf({{"prednet.h5", "prednet"}}, {"model", "persistence"});
  EXPECT_NE(e.find("--semantic-inputs persistence"), std::string::npos) << e;
  EXPECT_NE(e.find("'ours'"), std::string::npos) << e;
}
