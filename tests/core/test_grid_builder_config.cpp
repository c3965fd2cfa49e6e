#include <gtest/gtest.h>

#include <string>

#include "core/config/grid_builder.hpp"
#include "core/error.hpp"

using namespace ogm::core;

TEST(GridBuilderConfig, GroundMethodNamesRoundTripAndUnknownNamesAreRejected) {
  for (auto m : {GroundMethod::kRegionGrowing, GroundMethod::kFixedHeight, GroundMethod::kLabels})
    EXPECT_EQ(groundMethodFromName(groundMethodName(m)), m);
  EXPECT_EQ(groundMethodName(GroundMethod::kRegionGrowing), "region_growing");
  try {
    groundMethodFromName("mrf");
    FAIL() << "no exception";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'mrf'"), std::string::npos) << what;
    EXPECT_NE(what.find("region_growing, fixed_height, labels"), std::string::npos) << what;
  }
}
