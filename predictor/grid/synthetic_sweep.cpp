#include "predictor/grid/synthetic_sweep.hpp"

#include <cmath>
#include <limits>

#include "core/labels.hpp"
#include "core/pose.hpp"

namespace ogm::grid {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Hit {
  double t = kInf;
  std::uint16_t label = 0;
  std::uint32_t instance = 0;
};

// Intersect a ray with the plane z = a + s * max(0, x - x0) restricted to one side of
// the ramp start (piece 0: x <= x0, flat at a; piece 1: x > x0).
void groundPiece(const double o[3], const double d[3], double a, double s, double x0, bool ramp, double& t_out) {
  double t;
  if (!ramp) {
    if (std::abs(d[2]) < 1e-12) return;
    t = (a - o[2]) / d[2];
  } else {
    const double den = d[2] - s * d[0];
    if (std::abs(den) < 1e-12) return;
    t = (a + s * (o[0] - x0) - o[2]) / den;
  }
  if (!(t > 1e-6)) return;
  const double x = o[0] + t * d[0];
  if (ramp != (x > x0)) return;
  if (t < t_out) t_out = t;
}

}  // namespace

double syntheticGround(const SyntheticScene& sc, double x, double y) {
  double z = x > sc.ramp_start ? sc.ramp_slope * (x - sc.ramp_start) : 0.0;
  if (sc.road_half_width > 0 && std::abs(y) > sc.road_half_width) z += sc.curb_height;
  return z;
}

core::LabeledCloud syntheticSweep(const SyntheticScene& sc) {
  core::LabeledCloud cloud;
  cloud.reserve(static_cast<std::size_t>(sc.beams) * static_cast<std::size_t>(sc.columns));
  const double o[3] = {0.0, 0.0, sc.mount_height};
  for (int c = 0; c < sc.columns; ++c) {
    const double az = 2.0 * core::kPi * c / sc.columns;
    for (int b = 0; b < sc.beams; ++b) {
      const double el =
          (sc.elevation_max_deg + (sc.elevation_min_deg - sc.elevation_max_deg) * b / std::max(1, sc.beams - 1)) *
          core::kPi / 180.0;
      const double d[3] = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
      Hit best;
      if (sc.has_ground) {
        // Road and sidewalk surfaces (flat and ramp pieces), then the curb faces.
        for (int side = 0; side < 2; ++side) {
          const double a = side ? sc.curb_height : 0.0;
          for (int ramp = 0; ramp < 2; ++ramp) {
            double t = kInf;
            groundPiece(o, d, a, sc.ramp_slope, sc.ramp_start, ramp == 1, t);
            if (!(t < best.t)) continue;
            const double y = o[1] + t * d[1];
            const bool on_sidewalk = sc.road_half_width > 0 && std::abs(y) > sc.road_half_width;
            if (on_sidewalk != (side == 1)) continue;
            best = {t, static_cast<std::uint16_t>(side ? core::FineClass::kSidewalk : core::FineClass::kRoad), 0};
          }
        }
        if (sc.road_half_width > 0 && std::abs(d[1]) > 1e-12) {
          for (double yw : {sc.road_half_width, -sc.road_half_width}) {
            const double t = (yw - o[1]) / d[1];
            if (!(t > 1e-6 && t < best.t)) continue;
            const double x = o[0] + t * d[0], z = o[2] + t * d[2];
            const double g = x > sc.ramp_start ? sc.ramp_slope * (x - sc.ramp_start) : 0.0;
            if (z >= g && z <= g + sc.curb_height) best = {t, static_cast<std::uint16_t>(core::FineClass::kCurb), 0};
          }
        }
      }
      for (const SyntheticBox& bx : sc.boxes) {
        // Slab test in the box frame.
        const double cy = std::cos(bx.yaw), sy = std::sin(bx.yaw);
        const double g = syntheticGround(sc, bx.x, bx.y);
        const double ro[3] = {cy * (o[0] - bx.x) + sy * (o[1] - bx.y), -sy * (o[0] - bx.x) + cy * (o[1] - bx.y),
                              o[2] - (g + bx.bottom + 0.5 * bx.height)};
        const double rd[3] = {cy * d[0] + sy * d[1], -sy * d[0] + cy * d[1], d[2]};
        const double h[3] = {0.5 * bx.length, 0.5 * bx.width, 0.5 * bx.height};
        double t0 = 1e-6, t1 = best.t;
        bool hit = true;
        for (int k = 0; k < 3 && hit; ++k) {
          if (std::abs(rd[k]) < 1e-12) {
            hit = std::abs(ro[k]) <= h[k];
            continue;
          }
          double ta = (-h[k] - ro[k]) / rd[k], tb = (h[k] - ro[k]) / rd[k];
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta);
          t1 = std::min(t1, tb);
          hit = t0 <= t1;
        }
        if (hit && t0 < best.t) best = {t0, bx.label, bx.instance};
      }
      if (!(best.t * std::cos(el) <= sc.max_range)) continue;
      core::LabeledPoint p;
      p.x = static_cast<float>(o[0] + best.t * d[0]);
      p.y = static_cast<float>(o[1] + best.t * d[1]);
      p.z = static_cast<float>(o[2] + best.t * d[2]);
      p.label = best.label;
      p.instance = best.instance;
      p.ring = static_cast<std::uint16_t>(b);
      p.column = static_cast<std::uint16_t>(c);
      p.range = static_cast<float>(best.t);
      p.intensity = 0.5f;
      cloud.push_back(p);
    }
  }
  return cloud;
}

SyntheticScene syntheticStreet() {
  SyntheticScene sc;
  const auto car = static_cast<std::uint16_t>(core::FineClass::kCar);
  const auto building = static_cast<std::uint16_t>(core::FineClass::kBuilding);
  const auto pole = static_cast<std::uint16_t>(core::FineClass::kPole);
  std::uint32_t inst = 2;
  // Building walls both sides with gaps (side streets).
  for (double x = -60; x < 60; x += 25) {
    sc.boxes.push_back({x, 13.0, 0, 20, 4, 0, 12, building, 0});
    sc.boxes.push_back({x + 8, -13.5, 0, 18, 5, 0, 9, building, 0});
  }
  // Parked cars on both sides, moving cars in the lanes.
  for (double x = -40; x < 40; x += 7.5) {
    sc.boxes.push_back({x, 5.6, 0, 4.5, 1.8, 0.25, 1.3, car, inst++});
    if (static_cast<int>(x) % 3 == 0) sc.boxes.push_back({x + 3, -5.6, 0, 4.5, 1.8, 0.25, 1.3, car, inst++});
  }
  sc.boxes.push_back({9, -1.7, 0.05, 4.6, 1.9, 0.25, 1.4, car, inst++});
  sc.boxes.push_back({-11, 1.8, 3.1, 4.4, 1.8, 0.25, 1.4, car, inst++});
  sc.boxes.push_back({22, 1.7, 3.14, 12, 2.5, 0.3, 3.2, static_cast<std::uint16_t>(core::FineClass::kBus), inst++});
  for (double x = -45; x < 45; x += 15) {
    sc.boxes.push_back({x, 7.6, 0, 0.2, 0.2, 0, 5, pole, 0});
    sc.boxes.push_back({x + 5, -7.6, 0, 0.2, 0.2, 0, 5, pole, 0});
  }
  return sc;
}

}  // namespace ogm::grid
