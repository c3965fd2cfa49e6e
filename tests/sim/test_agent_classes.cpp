#include <gtest/gtest.h>

#include "sim/agent_classes.hpp"

using ogm::core::AgentClass;
using ogm::core::FineClass;
using ogm::sim::classifyVehicle;

TEST(AgentClasses, ExplicitClassesMapDirectly) {
  EXPECT_EQ(classifyVehicle("passenger", 4.5, 1.8).cls, AgentClass::kCar);
  EXPECT_EQ(classifyVehicle("passenger", 4.5, 1.8).shape, FineClass::kCar);
  EXPECT_EQ(classifyVehicle("truck", 7.1, 2.4).cls, AgentClass::kOtherVehicle);
  EXPECT_EQ(classifyVehicle("truck", 7.1, 2.4).shape, FineClass::kTruck);
  EXPECT_EQ(classifyVehicle("bus", 12, 2.5).shape, FineClass::kBus);
  EXPECT_EQ(classifyVehicle("coach", 14, 2.6).shape, FineClass::kBus);
  EXPECT_EQ(classifyVehicle("motorcycle", 2.2, 0.9).cls, AgentClass::kOtherVehicle);
  EXPECT_EQ(classifyVehicle("motorcycle", 2.2, 0.9).shape, FineClass::kMotorcycle);
  EXPECT_EQ(classifyVehicle("bicycle", 1.6, 0.65).cls, AgentClass::kBicyclist);
  EXPECT_EQ(classifyVehicle("bicycle", 1.6, 0.65).shape, FineClass::kBicyclist);
  EXPECT_EQ(classifyVehicle("pedestrian", 0.2, 0.5).cls, AgentClass::kPedestrian);
  EXPECT_EQ(classifyVehicle("tram", 30, 2.4).shape, FineClass::kOtherVehicle);
}

TEST(AgentClasses, GenericClassesMapBySize) {
  // delivery vans are cars (Waymo counts vans as cars); a long delivery truck is a truck.
  EXPECT_EQ(classifyVehicle("delivery", 6.5, 2.16).cls, AgentClass::kCar);
  EXPECT_EQ(classifyVehicle("delivery", 8.0, 2.4).shape, FineClass::kTruck);
  EXPECT_EQ(classifyVehicle("ignoring", 0.3, 0.5).cls, AgentClass::kPedestrian);
  EXPECT_EQ(classifyVehicle("custom1", 1.8, 0.7).cls, AgentClass::kBicyclist);
  EXPECT_EQ(classifyVehicle("custom2", 4.0, 1.8).cls, AgentClass::kCar);
  EXPECT_EQ(classifyVehicle("emergency", 10.0, 2.5).shape, FineClass::kTruck);
  EXPECT_EQ(classifyVehicle("authority", 18.0, 2.5).shape, FineClass::kBus);
  EXPECT_EQ(classifyVehicle("no-such-class", 4.0, 1.8).cls, AgentClass::kCar);
  EXPECT_EQ(classifyVehicle("evehicle", 4.2, 1.7).cls, AgentClass::kCar);
  // A passenger-class vehicle with a truck's size is not drawn as a car.
  EXPECT_EQ(classifyVehicle("passenger", 9.0, 2.5).cls, AgentClass::kOtherVehicle);
}

TEST(AgentClasses, PersonsArePedestrians) {
  EXPECT_EQ(ogm::sim::personKind().cls, AgentClass::kPedestrian);
  EXPECT_EQ(ogm::sim::personKind().shape, FineClass::kPedestrian);
}
