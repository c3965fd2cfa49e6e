#include "lidar/agent_mesh.hpp"

#include <algorithm>
#include <cmath>

namespace ogm::lidar {

using core::FineClass;

Mesh agentLocalMesh(FineClass shape, double L, double W, double H, FineClass lab, std::uint32_t inst) {
  Mesh m;
  L = std::max(L, 0.1);
  W = std::max(W, 0.1);
  H = std::max(H, 0.1);
  switch (shape) {
    case FineClass::kCar:
    case FineClass::kEgo: {
      // Body from the sills to the belt line, cabin (greenhouse) set back, four wheels.
      const double clear = 0.15 * H, belt = 0.6 * H, wheel_r = std::min(0.33, 0.5 * belt);
      m.addBox(0, 0, clear, 0, L, W, belt - clear, lab, inst);
      m.addBox(-0.08 * L, 0, belt, 0, 0.5 * L, 0.9 * W, H - belt, lab, inst);
      for (double sx : {-1.0, 1.0}) {
        for (double sy : {-1.0, 1.0}) {
          m.addBox(sx * (0.5 * L - 0.18 * L), sy * (0.5 * W - 0.12), 0, 0, 2 * wheel_r, 0.22, clear + 0.1, lab, inst);
        }
      }
      break;
    }
    case FineClass::kTruck: {
      const double cab = std::min(2.5, 0.3 * L), clear = 0.12 * H;
      m.addBox(0.5 * L - 0.5 * cab, 0, clear, 0, cab, W, 0.85 * H - clear, lab, inst);
      m.addBox(-0.5 * cab, 0, clear, 0, L - cab - 0.2, W, H - clear, lab, inst);
      for (double x : {0.5 * L - 0.6 * cab, -0.2 * L, -0.4 * L}) {
        for (double sy : {-1.0, 1.0}) m.addBox(x, sy * (0.5 * W - 0.15), 0, 0, 1.0, 0.3, clear + 0.1, lab, inst);
      }
      break;
    }
    case FineClass::kBus:
    case FineClass::kOtherVehicle: {
      const double clear = 0.1 * H;
      m.addBox(0, 0, clear, 0, L, W, H - clear, lab, inst);
      for (double sx : {-1.0, 1.0}) {
        for (double sy : {-1.0, 1.0})
          m.addBox(sx * 0.32 * L, sy * (0.5 * W - 0.15), 0, 0, 1.0, 0.3, clear + 0.1, lab, inst);
      }
      break;
    }
    case FineClass::kBicyclist:
    case FineClass::kBicycle:
    case FineClass::kMotorcyclist:
    case FineClass::kMotorcycle: {
      // Two wheels and a frame (thin), then the rider: legs, torso, head.
      const double wheel = std::min(0.7, 0.42 * L), frame_w = std::min(0.12, W), seat = std::min(0.9, 0.52 * H);
      m.addBox(0.5 * L - 0.5 * wheel, 0, 0, 0, wheel, frame_w, wheel, lab, inst);
      m.addBox(-0.5 * L + 0.5 * wheel, 0, 0, 0, wheel, frame_w, wheel, lab, inst);
      m.addBox(0, 0, 0.5 * wheel, 0, L - wheel, frame_w, seat - 0.5 * wheel, lab, inst);
      if (shape == FineClass::kBicyclist || shape == FineClass::kMotorcyclist) {
        const double rider_w = std::min(0.45, W), head = std::min(0.25, 0.15 * H);
        m.addBox(0.05 * L, 0, 0.35 * seat, 0, 0.3, rider_w, 0.65 * seat, lab, inst);  // legs
        m.addBox(-0.05 * L, 0, seat, 0, 0.35, rider_w, H - seat - head, lab, inst);   // torso
        m.addBox(0.0, 0, H - head, 0, 0.8 * head, 0.8 * head, head, lab, inst);       // head
      }
      break;
    }
    case FineClass::kPedestrian: {
      const double hip = 0.47 * H, shoulder = 0.82 * H, d = std::min(0.3, L), w = std::min(0.5, W);
      m.addBox(0, 0.25 * w, 0, 0, 0.6 * d, 0.35 * w, hip, lab, inst);                                     // left leg
      m.addBox(0, -0.25 * w, 0, 0, 0.6 * d, 0.35 * w, hip, lab, inst);                                    // right leg
      m.addBox(0, 0, hip, 0, d, 0.75 * w, shoulder - hip, lab, inst);                                     // torso
      m.addBox(0, 0.44 * w, hip + 0.05 * H, 0, 0.5 * d, 0.12 * w, shoulder - hip - 0.05 * H, lab, inst);  // arms
      m.addBox(0, -0.44 * w, hip + 0.05 * H, 0, 0.5 * d, 0.12 * w, shoulder - hip - 0.05 * H, lab, inst);
      m.addEllipsoid(Eigen::Vector3d(0, 0, 0.5 * (shoulder + H)), 0.5 * 0.7 * d, 0.5 * 0.4 * w, 0.5 * (H - shoulder), 8,
                     lab, inst);  // head
      break;
    }
    default:
      m.addBox(0, 0, 0, 0, L, W, H, lab, inst);
      break;
  }
  return m;
}

FineClass agentLabel(const core::Agent& a) { return a.is_ego ? FineClass::kEgo : a.shape; }

void placeVertices(const Mesh& local, double x, double y, double z, double yaw, std::vector<Eigen::Vector3f>& out) {
  const float c = static_cast<float>(std::cos(yaw)), s = static_cast<float>(std::sin(yaw));
  const float fx = static_cast<float>(x), fy = static_cast<float>(y), fz = static_cast<float>(z);
  out.resize(local.vertices.size());
  for (std::size_t i = 0; i < local.vertices.size(); ++i) {
    const auto& v = local.vertices[i];
    out[i] = {fx + c * v.x() - s * v.y(), fy + s * v.x() + c * v.y(), fz + v.z()};
  }
}

Mesh agentWorldMesh(const core::Agent& a, std::uint32_t instance) {
  Mesh m = agentLocalMesh(a.shape, a.length, a.width, a.height, agentLabel(a), instance);
  std::vector<Eigen::Vector3f> v;
  placeVertices(m, a.x, a.y, a.z, a.yaw, v);
  m.vertices = std::move(v);
  return m;
}

}  // namespace ogm::lidar
