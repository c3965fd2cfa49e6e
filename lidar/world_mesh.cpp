#include "lidar/world_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <optional>
#include <string>

#include "core/error.hpp"
#include "core/pose.hpp"
#include "lidar/random.hpp"

namespace ogm::lidar {
namespace {

using core::FineClass;
using core::LaneKind;
using Eigen::Vector2d;
using Eigen::Vector3d;

bool contains(const std::string& s, const char* sub) { return s.find(sub) != std::string::npos; }

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// Left normals of a polyline at its vertices (averaged over adjacent segments, miter-limited).
std::vector<Vector2d> vertexNormals(const std::vector<Vector3d>& p) {
  const std::size_t n = p.size();
  std::vector<Vector2d> seg(n > 1 ? n - 1 : 0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    Vector2d d = (p[i + 1] - p[i]).head<2>();
    const double len = d.norm();
    seg[i] = len > 1e-9 ? Vector2d(-d.y() / len, d.x() / len) : Vector2d(0, 0);
  }
  std::vector<Vector2d> out(n, Vector2d(0, 1));
  for (std::size_t i = 0; i < n; ++i) {
    Vector2d a = i > 0 ? seg[i - 1] : seg[i];
    Vector2d b = i + 1 < n ? seg[i] : seg[i - 1];
    if (a.squaredNorm() < 0.5) a = b;
    if (b.squaredNorm() < 0.5) b = a;
    Vector2d m = a + b;
    const double mn = m.norm();
    if (mn < 1e-9) {
      out[i] = a;
      continue;
    }
    m /= mn;
    const double cosh = std::max(0.5, m.dot(a));  // miter limit: at most 2x the offset
    out[i] = m / cosh;
  }
  return out;
}

std::vector<Vector3d> offsetLine(const std::vector<Vector3d>& p, const std::vector<Vector2d>& nrm, double d,
                                 double dz = 0.0) {
  std::vector<Vector3d> out(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    out[i] = Vector3d(p[i].x() + d * nrm[i].x(), p[i].y() + d * nrm[i].y(), p[i].z() + dz);
  }
  return out;
}

/// Drop repeated points of a polyline.
std::vector<Vector3d> cleanLine(const std::vector<Vector3d>& in) {
  std::vector<Vector3d> out;
  for (const auto& q : in) {
    if (out.empty() || (q - out.back()).head<2>().norm() > 1e-4) out.push_back(q);
  }
  return out;
}

/// Sub-polyline of `p` between arc lengths [s0, s1].
std::vector<Vector3d> subLine(const std::vector<Vector3d>& p, double s0, double s1) {
  std::vector<Vector3d> out;
  double s = 0.0;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    const double len = (p[i + 1] - p[i]).head<2>().norm();
    const double a = s, b = s + len;
    if (b >= s0 && a <= s1 && len > 1e-9) {
      const double t0 = std::clamp((s0 - a) / len, 0.0, 1.0), t1 = std::clamp((s1 - a) / len, 0.0, 1.0);
      const Vector3d q0 = p[i] + t0 * (p[i + 1] - p[i]), q1 = p[i] + t1 * (p[i + 1] - p[i]);
      if (out.empty() || (out.back() - q0).norm() > 1e-6) out.push_back(q0);
      out.push_back(q1);
    }
    s = b;
  }
  return out;
}

double lineLength(const std::vector<Vector3d>& p) {
  double s = 0;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) s += (p[i + 1] - p[i]).head<2>().norm();
  return s;
}

/// Point and unit direction at arc length s (extrapolated straight beyond either end).
std::pair<Vector3d, Vector2d> pointAt(const std::vector<Vector3d>& p, double s) {
  if (s < 0.0 && p.size() >= 2) {
    const Vector2d d = (p[1] - p[0]).head<2>().normalized();
    return {p[0] + s * Vector3d(d.x(), d.y(), 0.0), d};
  }
  double acc = 0;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    const double len = (p[i + 1] - p[i]).head<2>().norm();
    if (len < 1e-9) continue;
    if (acc + len >= s || i + 2 == p.size()) {
      const double t = std::clamp((s - acc) / len, 0.0, 1.0);
      if (s > acc + len && i + 2 == p.size()) {  // past the end
        const Vector2d d = (p[i + 1] - p[i]).head<2>() / len;
        return {p[i + 1] + (s - acc - len) * Vector3d(d.x(), d.y(), 0.0), d};
      }
      return {p[i] + t * (p[i + 1] - p[i]), (p[i + 1] - p[i]).head<2>() / len};
    }
    acc += len;
  }
  return {p.front(), Vector2d(1, 0)};
}

int laneIndex(const core::Lane& l) {
  const auto pos = l.id.rfind('_');
  if (pos == std::string::npos) return 0;
  try {
    return std::stoi(l.id.substr(pos + 1));
  } catch (...) {
    return 0;
  }
}

bool pointInPolygon(const Vector2d& p, const std::vector<Vector3d>& ring) {
  bool in = false;
  for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const auto &a = ring[i], &b = ring[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      in = !in;
    }
  }
  return in;
}

/// A regular 2-D grid of bytes over the network (keep-out raster for procedural placement).
struct Raster {
  Vector2d origin;
  double cell = 1.0;
  int nx = 0, ny = 0;
  std::vector<std::uint8_t> v;
  void init(const Vector2d& lo, const Vector2d& hi, double c) {
    cell = c;
    origin = lo;
    nx = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / c)));
    ny = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / c)));
    v.assign(static_cast<std::size_t>(nx) * ny, 0);
  }
  bool index(const Vector2d& p, int& i, int& j) const {
    i = static_cast<int>(std::floor((p.x() - origin.x()) / cell));
    j = static_cast<int>(std::floor((p.y() - origin.y()) / cell));
    return i >= 0 && j >= 0 && i < nx && j < ny;
  }
  void mark(const Vector2d& p, std::uint8_t bit) {
    int i, j;
    if (index(p, i, j)) v[static_cast<std::size_t>(j) * nx + i] |= bit;
  }
  /// Outside the raster counts as blocked.
  bool any(const Vector2d& p, std::uint8_t bits) const {
    int i, j;
    if (!index(p, i, j)) return true;
    return (v[static_cast<std::size_t>(j) * nx + i] & bits) != 0;
  }
};

constexpr std::uint8_t kRoadBit = 1, kBuildingBit = 2, kPropBit = 4, kWalkBit = 8;

/// Elevation of the network: lane and junction heights binned on a grid, gaps filled with
/// the nearest known cell (multi-source BFS), then bilinear lookup.
class HeightField {
 public:
  void build(const core::RoadGeometry& road, const Vector2d& lo, const Vector2d& hi, double cell) {
    cell_ = cell;
    lo_ = lo;
    nx_ = std::max(2, static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)) + 1);
    ny_ = std::max(2, static_cast<int>(std::ceil((hi.y() - lo.y()) / cell)) + 1);
    std::vector<double> sum(static_cast<std::size_t>(nx_) * ny_, 0.0);
    std::vector<int> cnt(sum.size(), 0);
    auto add = [&](const Vector3d& p) {
      const int i = static_cast<int>(std::lround((p.x() - lo_.x()) / cell_));
      const int j = static_cast<int>(std::lround((p.y() - lo_.y()) / cell_));
      if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return;
      sum[static_cast<std::size_t>(j) * nx_ + i] += p.z();
      ++cnt[static_cast<std::size_t>(j) * nx_ + i];
    };
    for (const auto& l : road.lanes) {
      for (std::size_t k = 0; k + 1 < l.centre.size(); ++k) {
        const double len = (l.centre[k + 1] - l.centre[k]).norm();
        const int steps = std::max(1, static_cast<int>(len / (0.5 * cell_)));
        for (int s = 0; s <= steps; ++s) add(l.centre[k] + (l.centre[k + 1] - l.centre[k]) * (double(s) / steps));
      }
      if (l.centre.size() == 1) add(l.centre[0]);
    }
    for (const auto& j : road.junctions) {
      for (const auto& p : j.polygon) add(p);
      add(j.centre);
    }
    z_.assign(sum.size(), 0.0);
    std::vector<char> known(sum.size(), 0);
    std::deque<std::size_t> q;
    for (std::size_t k = 0; k < sum.size(); ++k) {
      if (cnt[k] > 0) {
        z_[k] = sum[k] / cnt[k];
        known[k] = 1;
        q.push_back(k);
      }
    }
    while (!q.empty()) {
      const std::size_t k = q.front();
      q.pop_front();
      const int i = static_cast<int>(k % nx_), j = static_cast<int>(k / nx_);
      const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
      for (int d = 0; d < 4; ++d) {
        const int a = i + di[d], b = j + dj[d];
        if (a < 0 || b < 0 || a >= nx_ || b >= ny_) continue;
        const std::size_t m = static_cast<std::size_t>(b) * nx_ + a;
        if (known[m]) continue;
        known[m] = 1;
        z_[m] = z_[k];
        q.push_back(m);
      }
    }
  }
  double at(double x, double y) const {
    if (z_.empty()) return 0.0;
    const double fx = std::clamp((x - lo_.x()) / cell_, 0.0, nx_ - 1.000001);
    const double fy = std::clamp((y - lo_.y()) / cell_, 0.0, ny_ - 1.000001);
    const int i = static_cast<int>(fx), j = static_cast<int>(fy);
    const double u = fx - i, v = fy - j;
    auto Z = [&](int a, int b) { return z_[static_cast<std::size_t>(b) * nx_ + a]; };
    return (1 - u) * (1 - v) * Z(i, j) + u * (1 - v) * Z(i + 1, j) + (1 - u) * v * Z(i, j + 1) +
           u * v * Z(i + 1, j + 1);
  }

 private:
  double cell_ = 5.0;
  Vector2d lo_ = Vector2d::Zero();
  int nx_ = 0, ny_ = 0;
  std::vector<double> z_;
};

class Builder {
 public:
  Builder(const core::RoadGeometry& road, std::uint64_t seed, const WorldMeshOptions& opt)
      : road_(road), seed_(seed), opt_(opt) {}

  Mesh run(WorldMeshStats* stats) {
    validate();
    bounds();
    heights_.build(road_, lo_, hi_, std::max(opt_.terrain_cell_m, 1.0));
    rasterRoads();
    lanes();
    junctions();
    terrain();
    polygons();
    pois();
    trafficLights();
    if (opt_.procedural_buildings && !has_building_polygons_) proceduralBuildings();
    if (opt_.procedural_props && road_.pois.empty()) proceduralProps();
    if (stats) {
      stats_.triangles_per_class.fill(0);
      for (auto l : mesh_.label) ++stats_.triangles_per_class[l];
      *stats = stats_;
    }
    return std::move(mesh_);
  }

 private:
  void validate() {
    for (const auto& l : road_.lanes) {
      if (!(l.width > 0.0) || !std::isfinite(l.width)) {
        throw core::Error("lidar::buildStaticMesh(...) : lane '" + l.id + "' has width " + std::to_string(l.width) +
                          " (must be positive)");
      }
      for (const auto& p : l.centre) {
        if (!p.allFinite())
          throw core::Error("lidar::buildStaticMesh(...) : lane '" + l.id + "' has a non-finite point");
      }
    }
    for (const auto& p : road_.polygons) {
      if (p.fill || isBuilding(p)) validatePolygon(p);
    }
  }

  static bool isBuilding(const core::Polygon& p) { return contains(lower(p.type), "building"); }

  void bounds() {
    Vector2d lo(1e18, 1e18), hi(-1e18, -1e18);
    auto grow = [&](const Vector3d& p) {
      lo = lo.cwiseMin(p.head<2>());
      hi = hi.cwiseMax(p.head<2>());
    };
    for (const auto& l : road_.lanes)
      for (const auto& p : l.centre) grow(p);
    for (const auto& j : road_.junctions)
      for (const auto& p : j.polygon) grow(p);
    for (const auto& p : road_.polygons)
      for (const auto& q : p.shape) grow(q);
    for (const auto& p : road_.pois) grow(p.position);
    if (road_.max.x() > road_.min.x() && road_.max.y() > road_.min.y()) {
      lo = lo.cwiseMin(road_.min);
      hi = hi.cwiseMax(road_.max);
    }
    if (lo.x() > hi.x()) lo = hi = Vector2d::Zero();
    net_lo_ = lo;
    net_hi_ = hi;
    lo_ = lo - Vector2d::Constant(opt_.terrain_margin_m);
    hi_ = hi + Vector2d::Constant(opt_.terrain_margin_m);
  }

  void rasterRoads() {
    raster_.init(net_lo_ - Vector2d::Constant(40.0), net_hi_ + Vector2d::Constant(40.0), 1.0);
    for (const auto& l : road_.lanes) {
      const auto c = cleanLine(l.centre);
      if (l.kind == LaneKind::kWalkingArea && c.size() >= 3) {
        markPolygon(c, kWalkBit);
        continue;
      }
      // Carriageway (with a margin) and sidewalks (with a small one) are kept apart so that
      // lamps and signs may stand on a sidewalk but never on the road.
      const bool walk = l.kind == LaneKind::kSidewalk;
      const std::uint8_t bit = walk ? kWalkBit : kRoadBit;
      const double half = 0.5 * l.width + (walk ? 0.1 : 0.6);
      for (std::size_t i = 0; i + 1 < c.size(); ++i) {
        const Vector2d a = c[i].head<2>(), b = c[i + 1].head<2>();
        const double len = (b - a).norm();
        if (len < 1e-9) continue;
        const Vector2d d = (b - a) / len, n(-d.y(), d.x());
        for (double s = 0; s <= len + 1e-9; s += 0.25) {
          for (double t = -half; t <= half + 1e-9; t += 0.25) raster_.mark(a + d * std::min(s, len) + n * t, bit);
        }
      }
    }
    for (const auto& j : road_.junctions) {
      const auto r = cleanRing(j.polygon);
      if (r.size() >= 3) markPolygon(r, kRoadBit);
      raster_.mark(j.centre.head<2>(), kRoadBit);
    }
  }

  void markPolygon(const std::vector<Vector3d>& ring, std::uint8_t bit) {
    Vector2d lo(1e18, 1e18), hi(-1e18, -1e18);
    for (const auto& p : ring) {
      lo = lo.cwiseMin(p.head<2>());
      hi = hi.cwiseMax(p.head<2>());
    }
    for (double x = lo.x() - 1.0; x <= hi.x() + 1.0; x += 0.5) {
      for (double y = lo.y() - 1.0; y <= hi.y() + 1.0; y += 0.5) {
        if (pointInPolygon(Vector2d(x, y), ring)) raster_.mark(Vector2d(x, y), bit);
      }
    }
  }

  void lanes() {
    const double h = opt_.sidewalk_height_m;
    std::map<std::string, std::vector<const core::Lane*>> by_edge;
    for (const auto& l : road_.lanes) {
      const auto c = cleanLine(l.centre);
      if (l.kind == LaneKind::kWalkingArea) {
        // SUMO gives walking areas as outlines: a raised sidewalk patch with curb faces.
        if (c.size() >= 3) mesh_.addExtrusion(c, 0.0, h, FineClass::kCurb, FineClass::kSidewalk);
        continue;
      }
      if (c.size() < 2) continue;
      const auto n = vertexNormals(c);
      const double w = 0.5 * l.width;
      if (l.kind == LaneKind::kSidewalk) {
        const auto left = offsetLine(c, n, w, h), right = offsetLine(c, n, -w, h);
        mesh_.addStrip(left, right, FineClass::kSidewalk);
        const auto left0 = offsetLine(c, n, w, 0.0), right0 = offsetLine(c, n, -w, 0.0);
        mesh_.addStrip(left0, left, FineClass::kCurb);  // vertical kerb faces on both sides
        mesh_.addStrip(right, right0, FineClass::kCurb);
        continue;
      }
      if (l.kind == LaneKind::kCrossing) {
        mesh_.addStrip(offsetLine(c, n, w, 0.005), offsetLine(c, n, -w, 0.005), FineClass::kRoad);
        if (opt_.lane_markers) zebra(c, n, w);
        continue;
      }
      mesh_.addStrip(offsetLine(c, n, w), offsetLine(c, n, -w), FineClass::kRoad);
      if (!l.edge_id.empty() && l.edge_id[0] != ':') by_edge[l.edge_id].push_back(&l);
    }
    if (!opt_.lane_markers) return;
    for (auto& [edge, ls] : by_edge) {
      std::sort(ls.begin(), ls.end(),
                [](const core::Lane* a, const core::Lane* b) { return laneIndex(*a) < laneIndex(*b); });
      for (std::size_t k = 0; k < ls.size(); ++k) {
        const auto c = cleanLine(ls[k]->centre);
        if (c.size() < 2) continue;
        const auto n = vertexNormals(c);
        const double w = 0.5 * ls[k]->width;
        if (k == 0) marker(c, n, -w + 0.2, 0.0, 0.0);  // solid edge line on the right
        if (k + 1 < ls.size())
          marker(c, n, w, 3.0, 6.0);  // dashed line to the next lane
        else
          marker(c, n, w - 0.2, 0.0, 0.0);  // solid line on the left
      }
    }
  }

  /// A 0.15 m wide marking along the polyline offset by d; dash/gap 0 = solid.
  void marker(const std::vector<Vector3d>& c, const std::vector<Vector2d>& n, double d, double dash, double gap) {
    const auto line = offsetLine(c, n, d, 0.0);
    const double len = lineLength(line);
    if (len < 1.0) return;
    auto emit = [&](double s0, double s1) {
      const auto part = cleanLine(subLine(line, s0, s1));
      if (part.size() < 2) return;
      const auto pn = vertexNormals(part);
      mesh_.addStrip(offsetLine(part, pn, 0.075, 0.01), offsetLine(part, pn, -0.075, 0.01), FineClass::kLaneMarker);
    };
    if (dash <= 0.0) {
      emit(0.5, len - 0.5);
      return;
    }
    for (double s = 1.0; s + dash < len - 1.0; s += dash + gap) emit(s, s + dash);
  }

  void zebra(const std::vector<Vector3d>& c, const std::vector<Vector2d>&, double half_width) {
    // Bars 0.5 m long along the walking direction every 1.0 m, spanning the crossing's width.
    const double len = lineLength(c);
    for (double s = 0.5; s + 0.5 < len; s += 1.0) {
      const auto part = cleanLine(subLine(c, s, s + 0.5));
      if (part.size() < 2) continue;
      const auto pn = vertexNormals(part);
      mesh_.addStrip(offsetLine(part, pn, 0.9 * half_width, 0.012), offsetLine(part, pn, -0.9 * half_width, 0.012),
                     FineClass::kLaneMarker);
    }
  }

  void junctions() {
    for (const auto& j : road_.junctions) mesh_.addPolygon(j.polygon, -0.002, FineClass::kRoad);
  }

  void terrain() {
    const double span = std::max(hi_.x() - lo_.x(), hi_.y() - lo_.y());
    const double cell = std::max(opt_.terrain_cell_m, span / 800.0);
    const int nx = std::max(1, static_cast<int>(std::ceil((hi_.x() - lo_.x()) / cell)));
    const int ny = std::max(1, static_cast<int>(std::ceil((hi_.y() - lo_.y()) / cell)));
    const auto base = static_cast<std::uint32_t>(mesh_.vertices.size());
    for (int j = 0; j <= ny; ++j) {
      for (int i = 0; i <= nx; ++i) {
        const double x = lo_.x() + i * cell, y = lo_.y() + j * cell;
        mesh_.vertices.emplace_back(static_cast<float>(x), static_cast<float>(y),
                                    static_cast<float>(heights_.at(x, y) - opt_.terrain_drop_m));
      }
    }
    const auto row = static_cast<std::uint32_t>(nx + 1);
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const std::uint32_t a = base + static_cast<std::uint32_t>(j) * row + static_cast<std::uint32_t>(i);
        mesh_.triangles.push_back({a, a + 1, a + row + 1});
        mesh_.triangles.push_back({a, a + row + 1, a + row});
        for (int k = 0; k < 2; ++k) {
          mesh_.label.push_back(static_cast<std::uint16_t>(FineClass::kOtherGround));
          mesh_.instance.push_back(0);
        }
      }
    }
  }

  double ground(double x, double y) const { return heights_.at(x, y); }

  void polygons() {
    for (const auto& p : road_.polygons) {
      const std::string t = lower(p.type);
      std::vector<Vector3d> ring = cleanRing(p.shape);
      if (isBuilding(p)) {
        has_building_polygons_ = true;
        double zmin = 1e18;
        for (auto& q : ring) zmin = std::min(zmin, ground(q.x(), q.y()));
        for (auto& q : ring) q.z() = zmin;
        mesh_.addExtrusion(ring, -0.5, buildingHeight(p, seed_, opt_), FineClass::kBuilding, FineClass::kBuilding);
        ++stats_.buildings;
        markPolygon(ring, kBuildingBit);
        continue;
      }
      if (!p.fill || ring.size() < 3) continue;
      for (auto& q : ring) q.z() = ground(q.x(), q.y());
      const bool woods = contains(t, "forest") || contains(t, "wood") || contains(t, "scrub");
      if (woods || contains(t, "park") || contains(t, "grass") || contains(t, "garden") || contains(t, "meadow") ||
          contains(t, "green")) {
        mesh_.addPolygon(ring, -opt_.terrain_drop_m + 0.03, FineClass::kWalkable);
        if (woods) forest(p, ring);
      } else if (contains(t, "parking")) {
        mesh_.addPolygon(ring, -0.01, FineClass::kRoad);
      }
    }
  }

  void forest(const core::Polygon& p, const std::vector<Vector3d>& ring) {
    Vector2d lo(1e18, 1e18), hi(-1e18, -1e18);
    for (const auto& q : ring) {
      lo = lo.cwiseMin(q.head<2>());
      hi = hi.cwiseMax(q.head<2>());
    }
    Rng rng(hashKeys(seed_, hashString(p.id), 7));
    const int n = std::min(2000, static_cast<int>(std::abs(signedArea(ring)) / 60.0));
    for (int k = 0; k < n; ++k) {
      const Vector2d q(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()));
      if (pointInPolygon(q, ring) && !raster_.any(q, kRoadBit | kWalkBit)) tree(q, rng);
    }
  }

  void tree(const Vector2d& q, Rng& rng) {
    const double z = ground(q.x(), q.y());
    const double trunk_h = rng.uniform(1.8, 3.2), trunk_r = rng.uniform(0.12, 0.22), crown = rng.uniform(1.4, 2.8);
    mesh_.addPrism(q.x(), q.y(), z - 0.2, z + trunk_h + 0.3 * crown, trunk_r, 6, FineClass::kTreeTrunk);
    mesh_.addEllipsoid(Vector3d(q.x(), q.y(), z + trunk_h + 0.8 * crown), crown, crown, 0.9 * crown, 10,
                       FineClass::kVegetation);
    raster_.mark(q, kPropBit);
    ++stats_.trees;
  }

  void lamp(const Vector2d& q, const Vector2d& toward_road, Rng& rng) {
    const double z = ground(q.x(), q.y()), h = rng.uniform(6.0, 8.0);
    mesh_.addPrism(q.x(), q.y(), z - 0.2, z + h, 0.09, 6, FineClass::kPole);
    const Vector2d arm = q + toward_road * 0.9;
    mesh_.addBox(arm.x(), arm.y(), z + h - 0.15, std::atan2(toward_road.y(), toward_road.x()), 1.8, 0.12, 0.15,
                 FineClass::kPole);
    raster_.mark(q, kPropBit);
    ++stats_.poles;
  }

  void sign(const Vector2d& q, const Vector2d& dir) {
    const double z = ground(q.x(), q.y());
    mesh_.addPrism(q.x(), q.y(), z - 0.2, z + 2.1, 0.04, 6, FineClass::kPole);
    // The plate faces oncoming traffic (its normal along the road direction).
    mesh_.addBox(q.x(), q.y(), z + 2.1, std::atan2(dir.y(), dir.x()), 0.04, 0.7, 0.7, FineClass::kSign);
    raster_.mark(q, kPropBit);
    ++stats_.signs;
    ++stats_.poles;
  }

  void trafficLight(const Vector2d& q, const Vector2d& dir) {
    const double z = ground(q.x(), q.y());
    mesh_.addPrism(q.x(), q.y(), z - 0.2, z + 3.0, 0.08, 6, FineClass::kPole);
    mesh_.addBox(q.x(), q.y(), z + 3.0, std::atan2(dir.y(), dir.x()), 0.3, 0.35, 1.0, FineClass::kTrafficLight);
    raster_.mark(q, kPropBit);
    ++stats_.traffic_lights;
    ++stats_.poles;
  }

  void pois() {
    for (const auto& p : road_.pois) {
      if (!p.position.allFinite())
        throw core::Error("lidar::buildStaticMesh(...) : POI '" + p.id + "' has a non-finite position");
      const std::string t = lower(p.type);
      const Vector2d q = p.position.head<2>();
      Rng rng(hashKeys(seed_, hashString(p.id), 11));
      if (contains(t, "tree")) {
        tree(q, rng);
      } else if (contains(t, "traffic_signal") || contains(t, "traffic_light")) {
        trafficLight(q, Vector2d(1, 0));
      } else if (contains(t, "sign")) {
        sign(q, Vector2d(1, 0));
      } else if (contains(t, "pole") || contains(t, "lamp") || contains(t, "light")) {
        lamp(q, Vector2d(1, 0), rng);
      }
    }
  }

  /// Rightmost and leftmost lanes of each (non-internal) edge, sorted by edge id.
  struct EdgeSides {
    const core::Lane* right = nullptr;  ///< lowest index (SUMO: lane 0 is the rightmost)
    const core::Lane* left = nullptr;
    const core::Lane* right_road = nullptr;  ///< rightmost lane that is not a sidewalk
  };
  std::map<std::string, EdgeSides> edgeSides() const {
    std::map<std::string, EdgeSides> e;
    for (const auto& l : road_.lanes) {
      if (l.edge_id.empty() || l.edge_id[0] == ':') continue;
      if (l.kind == LaneKind::kCrossing || l.kind == LaneKind::kWalkingArea || l.centre.size() < 2) continue;
      auto& s = e[l.edge_id];
      if (!s.right || laneIndex(l) < laneIndex(*s.right)) s.right = &l;
      if (!s.left || laneIndex(l) > laneIndex(*s.left)) s.left = &l;
      if (l.kind != LaneKind::kSidewalk && (!s.right_road || laneIndex(l) < laneIndex(*s.right_road)))
        s.right_road = &l;
    }
    return e;
  }

  void trafficLights() {
    for (const auto& j : road_.junctions) {
      if (!j.traffic_light) continue;
      double radius = 0.0;
      for (const auto& p : j.polygon) radius = std::max(radius, (p - j.centre).head<2>().norm());
      radius = std::max(radius, 5.0) + 3.0;
      for (const auto& [id, s] : edgeSides()) {
        if (!s.right_road) continue;
        const auto c = cleanLine(s.right_road->centre);
        if (c.size() < 2 || (c.back() - j.centre).head<2>().norm() > radius) continue;
        const Vector2d d = (c.back() - c[c.size() - 2]).head<2>().normalized();
        const Vector2d right(d.y(), -d.x());
        double off = 0.5 * s.right_road->width + 1.0;
        if (s.right && s.right != s.right_road) off += s.right->width;  // past the sidewalk's inner half
        Vector2d q = c.back().head<2>() + right * off - d * 1.0;
        trafficLight(q, d);
      }
    }
  }

  /// The outer boundary of an edge on one side: the outermost lane offset by half its width.
  std::vector<Vector3d> boundary(const core::Lane& l, bool right_side) const {
    const auto c = cleanLine(l.centre);
    const auto n = vertexNormals(c);
    return offsetLine(c, n, (right_side ? -1.0 : 1.0) * 0.5 * l.width);
  }

  bool footprintFree(const Vector2d& c, const Vector2d& d, double l, double w, std::uint8_t bits) const {
    const Vector2d n(-d.y(), d.x());
    for (double s = -0.5 * l; s <= 0.5 * l + 1e-9; s += 0.8) {
      for (double t = -0.5 * w; t <= 0.5 * w + 1e-9; t += 0.8) {
        if (raster_.any(c + d * s + n * t, bits)) return false;
      }
    }
    return true;
  }

  void markFootprint(const Vector2d& c, const Vector2d& d, double l, double w, std::uint8_t bit) {
    const Vector2d n(-d.y(), d.x());
    for (double s = -0.5 * l - 1.0; s <= 0.5 * l + 1.0; s += 0.5) {
      for (double t = -0.5 * w - 1.0; t <= 0.5 * w + 1.0; t += 0.5) raster_.mark(c + d * s + n * t, bit);
    }
  }

  // Procedural blocks: rows of buildings set back from the outer lane boundary of each edge,
  // on both sides; the keep-out raster stops them from entering any road, junction or
  // other building.
  void proceduralBuildings() {
    for (const auto& [id, s] : edgeSides()) {
      for (bool right_side : {true, false}) {
        const core::Lane* outer = right_side ? s.right : s.left;
        if (!outer) continue;
        const auto line = boundary(*outer, right_side);
        const double len = lineLength(line);
        Rng rng(hashKeys(seed_, hashString(id), right_side ? 21 : 22));
        // Rows run a little past both ends of the edge so corner lots get buildings too
        // (the keep-out raster stops them at the crossing streets).
        for (double pos = rng.uniform(-14.0, -8.0); pos < len + 8.0;) {
          const double front = rng.uniform(10.0, 24.0), depth = rng.uniform(8.0, 18.0);
          const double setback = rng.uniform(3.0, 7.0),
                       height = rng.uniform(opt_.building_height_min_m, opt_.building_height_max_m);
          const double mid = pos + 0.5 * front;
          pos += front + rng.uniform(1.0, 6.0);
          if (mid > len + 8.0) break;
          auto [p, d] = pointAt(line, mid);
          const Vector2d out_n = right_side ? Vector2d(d.y(), -d.x()) : Vector2d(-d.y(), d.x());
          const Vector2d centre = p.head<2>() + out_n * (setback + 0.5 * depth);
          if (!footprintFree(centre, d, front, depth, kRoadBit | kWalkBit | kBuildingBit)) continue;
          const double z = std::min({ground(centre.x(), centre.y()), ground(p.x(), p.y())});
          mesh_.addBox(centre.x(), centre.y(), z - 0.5, std::atan2(d.y(), d.x()), front, depth, height + 0.5,
                       FineClass::kBuilding);
          markFootprint(centre, d, front, depth, kBuildingBit);
          ++stats_.buildings;
          ++stats_.procedural_buildings;
        }
      }
    }
  }

  void proceduralProps() {
    for (const auto& [id, s] : edgeSides()) {
      for (bool right_side : {true, false}) {
        const core::Lane* outer = right_side ? s.right : s.left;
        if (!outer) continue;
        const auto line = boundary(*outer, right_side);
        const double len = lineLength(line);
        if (len < 8.0) continue;
        Rng rng(hashKeys(seed_, hashString(id), right_side ? 31 : 32));
        // Lamps and signs stand on the sidewalk's outer edge (or just off the road without
        // one); trees in the verge beyond.
        const bool sidewalk = outer->kind == LaneKind::kSidewalk;
        const double furniture_off = sidewalk ? -0.35 : 0.9;
        auto place = [&](double at, double offset, double clearance,
                         std::uint8_t avoid) -> std::optional<std::pair<Vector2d, Vector2d>> {
          auto [p, d] = pointAt(line, at);
          const Vector2d out_n = right_side ? Vector2d(d.y(), -d.x()) : Vector2d(-d.y(), d.x());
          const Vector2d q = p.head<2>() + out_n * offset;
          for (double a = 0; a < 2 * core::kPi; a += core::kPi / 4) {
            if (raster_.any(q + clearance * Vector2d(std::cos(a), std::sin(a)), avoid)) return std::nullopt;
          }
          if (raster_.any(q, avoid)) return std::nullopt;
          return std::make_pair(q, Vector2d(-out_n));
        };
        const std::uint8_t hard = kRoadBit | kBuildingBit | kPropBit;
        for (double at = rng.uniform(3.0, 10.0); at < len - 3.0; at += rng.uniform(11.0, 19.0)) {
          if (auto q = place(at, 1.6, 0.6, hard | kWalkBit)) tree(q->first, rng);
        }
        for (double at = rng.uniform(5.0, 20.0); at < len - 3.0; at += rng.uniform(28.0, 40.0)) {
          if (auto q = place(at, furniture_off, 0.2, hard)) lamp(q->first, q->second, rng);
        }
        if (right_side && len > 25.0 && rng.uniform() < 0.6) {
          const Vector2d d = pointAt(line, len - 12.0).second;
          if (auto q = place(len - 12.0, furniture_off, 0.2, hard)) sign(q->first, -d);
        }
      }
    }
  }

  const core::RoadGeometry& road_;
  std::uint64_t seed_;
  WorldMeshOptions opt_;
  Mesh mesh_;
  WorldMeshStats stats_;
  HeightField heights_;
  Raster raster_;
  Vector2d lo_, hi_, net_lo_, net_hi_;
  bool has_building_polygons_ = false;
};

}  // namespace

void validatePolygon(const core::Polygon& p) {
  const std::string what = "polygon '" + p.id + "' (type '" + p.type + "')";
  for (const auto& q : p.shape) {
    if (!q.allFinite()) throw core::Error(what + ": non-finite coordinate in its shape");
  }
  const auto ring = cleanRing(p.shape);
  if (ring.size() < 3) {
    throw core::Error(what + ": degenerate shape with " + std::to_string(ring.size()) +
                      " distinct non-collinear vertices (need at least 3)");
  }
  if (std::abs(signedArea(ring)) < 1e-3) throw core::Error(what + ": degenerate shape with zero area");
}

double buildingHeight(const core::Polygon& p, std::uint64_t seed, const WorldMeshOptions& opt) {
  auto number = [&](const char* key) -> std::optional<double> {
    const auto it = p.params.find(key);
    if (it == p.params.end()) return std::nullopt;
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(it->second, &used);
    } catch (...) {
      used = 0;
    }
    // Tolerate a unit suffix such as "12 m".
    if (used == 0 || !std::isfinite(v) || v <= 0.0) {
      throw core::Error("polygon '" + p.id + "': param '" + key + "' = '" + it->second + "' is not a positive number");
    }
    return v;
  };
  if (auto h = number("height")) return *h;
  if (auto lv = number("building:levels")) return 3.0 * *lv + 1.0;
  const double lo = opt.building_height_min_m, hi = std::max(opt.building_height_max_m, lo);
  return lo + (hi - lo) * toUnit(hashKeys(seed, hashString(p.id), hashString(p.type)));
}

Mesh buildStaticMesh(const core::RoadGeometry& road, std::uint64_t seed, const WorldMeshOptions& opt,
                     WorldMeshStats* stats) {
  return Builder(road, seed, opt).run(stats);
}

}  // namespace ogm::lidar
