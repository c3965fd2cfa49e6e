#include <gtest/gtest.h>

#include "core/error.hpp"
#include "core/world_state.hpp"

using namespace ogm::core;

TEST(WorldState, FindsEgoOrThrows) {
  WorldState w;
  EXPECT_THROW(w.egoAgent(), Error);
  Agent a;
  a.id = "ego";
  a.is_ego = true;
  w.agents.push_back(a);
  EXPECT_EQ(w.egoAgent().id, "ego");
  EXPECT_EQ(agentClassName(AgentClass::kOtherVehicle), "other_vehicle");
}
