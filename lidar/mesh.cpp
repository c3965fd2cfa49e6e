#include "lidar/mesh.hpp"

#include <algorithm>
#include <cmath>

#include "core/pose.hpp"

namespace ogm::lidar {
namespace {

using V3 = Eigen::Vector3f;

V3 f(const Eigen::Vector3d& p) { return p.cast<float>(); }

double cross2(const Eigen::Vector3d& o, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

bool pointInTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                     const Eigen::Vector3d& c) {
  const double d1 = cross2(a, b, p), d2 = cross2(b, c, p), d3 = cross2(c, a, p);
  return d1 >= 0 && d2 >= 0 && d3 >= 0;  // CCW triangle, boundary counts as inside
}

}  // namespace

void Mesh::clear() {
  vertices.clear();
  triangles.clear();
  label.clear();
  instance.clear();
}

void Mesh::append(const Mesh& o) {
  const auto base = static_cast<std::uint32_t>(vertices.size());
  vertices.insert(vertices.end(), o.vertices.begin(), o.vertices.end());
  for (const auto& t : o.triangles) triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  label.insert(label.end(), o.label.begin(), o.label.end());
  instance.insert(instance.end(), o.instance.begin(), o.instance.end());
}

void Mesh::addTriangle(const V3& a, const V3& b, const V3& c, core::FineClass cls, std::uint32_t inst) {
  const auto i = static_cast<std::uint32_t>(vertices.size());
  vertices.push_back(a);
  vertices.push_back(b);
  vertices.push_back(c);
  triangles.push_back({i, i + 1, i + 2});
  label.push_back(static_cast<std::uint16_t>(cls));
  instance.push_back(inst);
}

void Mesh::addQuad(const V3& a, const V3& b, const V3& c, const V3& d, core::FineClass cls, std::uint32_t inst) {
  const auto i = static_cast<std::uint32_t>(vertices.size());
  vertices.push_back(a);
  vertices.push_back(b);
  vertices.push_back(c);
  vertices.push_back(d);
  triangles.push_back({i, i + 1, i + 2});
  triangles.push_back({i, i + 2, i + 3});
  for (int k = 0; k < 2; ++k) {
    label.push_back(static_cast<std::uint16_t>(cls));
    instance.push_back(inst);
  }
}

void Mesh::addBox(double x, double y, double z0, double yaw, double l, double w, double h, core::FineClass cls,
                  std::uint32_t inst) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const auto base = static_cast<std::uint32_t>(vertices.size());
  for (int k = 0; k < 8; ++k) {
    const double lx = (k & 1 ? 0.5 : -0.5) * l, ly = (k & 2 ? 0.5 : -0.5) * w, z = k & 4 ? z0 + h : z0;
    vertices.emplace_back(static_cast<float>(x + c * lx - s * ly), static_cast<float>(y + s * lx + c * ly),
                          static_cast<float>(z));
  }
  // 6 faces as quads of corner indices (bit 0: +x, bit 1: +y, bit 2: top).
  static constexpr int kFaces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                       {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : kFaces) {
    triangles.push_back({base + q[0], base + q[1], base + q[2]});
    triangles.push_back({base + q[0], base + q[2], base + q[3]});
    for (int k = 0; k < 2; ++k) {
      label.push_back(static_cast<std::uint16_t>(cls));
      instance.push_back(inst);
    }
  }
}

void Mesh::addPrism(double x, double y, double z0, double z1, double r, int sides, core::FineClass cls,
                    std::uint32_t inst) {
  const auto base = static_cast<std::uint32_t>(vertices.size());
  for (int k = 0; k < sides; ++k) {
    const double a = 2.0 * core::kPi * k / sides;
    const float px = static_cast<float>(x + r * std::cos(a)), py = static_cast<float>(y + r * std::sin(a));
    vertices.emplace_back(px, py, static_cast<float>(z0));
    vertices.emplace_back(px, py, static_cast<float>(z1));
  }
  const auto top = static_cast<std::uint32_t>(vertices.size());
  vertices.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z1));
  const auto u = static_cast<std::uint32_t>(sides);
  for (std::uint32_t k = 0; k < u; ++k) {
    const std::uint32_t a0 = base + 2 * k, a1 = a0 + 1, b0 = base + 2 * ((k + 1) % u), b1 = b0 + 1;
    triangles.push_back({a0, b0, b1});
    triangles.push_back({a0, b1, a1});
    triangles.push_back({a1, b1, top});
    for (int n = 0; n < 3; ++n) {
      label.push_back(static_cast<std::uint16_t>(cls));
      instance.push_back(inst);
    }
  }
}

void Mesh::addEllipsoid(const Eigen::Vector3d& c, double rx, double ry, double rz, int seg, core::FineClass cls,
                        std::uint32_t inst) {
  const int rings = std::max(2, seg / 2);
  const auto base = static_cast<std::uint32_t>(vertices.size());
  // Vertices: south pole, (rings - 1) latitude rings of `seg` vertices, north pole.
  vertices.emplace_back(f(c + Eigen::Vector3d(0, 0, -rz)));
  for (int i = 1; i < rings; ++i) {
    const double phi = -0.5 * core::kPi + core::kPi * i / rings;
    for (int k = 0; k < seg; ++k) {
      const double th = 2.0 * core::kPi * k / seg;
      vertices.emplace_back(f(c + Eigen::Vector3d(rx * std::cos(phi) * std::cos(th), ry * std::cos(phi) * std::sin(th),
                                                  rz * std::sin(phi))));
    }
  }
  const auto north = static_cast<std::uint32_t>(vertices.size());
  vertices.emplace_back(f(c + Eigen::Vector3d(0, 0, rz)));
  auto idx = [&](int ring, int k) { return base + 1 + static_cast<std::uint32_t>((ring - 1) * seg + (k % seg)); };
  auto push = [&](std::uint32_t a, std::uint32_t b, std::uint32_t d) {
    triangles.push_back({a, b, d});
    label.push_back(static_cast<std::uint16_t>(cls));
    instance.push_back(inst);
  };
  for (int k = 0; k < seg; ++k) {
    push(base, idx(1, k + 1), idx(1, k));
    push(north, idx(rings - 1, k), idx(rings - 1, k + 1));
    for (int i = 1; i + 1 < rings; ++i) {
      push(idx(i, k), idx(i, k + 1), idx(i + 1, k + 1));
      push(idx(i, k), idx(i + 1, k + 1), idx(i + 1, k));
    }
  }
}

void Mesh::addStrip(const std::vector<Eigen::Vector3d>& left, const std::vector<Eigen::Vector3d>& right,
                    core::FineClass cls, std::uint32_t inst) {
  const std::size_t n = std::min(left.size(), right.size());
  for (std::size_t i = 0; i + 1 < n; ++i) addQuad(f(right[i]), f(right[i + 1]), f(left[i + 1]), f(left[i]), cls, inst);
}

std::vector<Eigen::Vector3d> cleanRing(const std::vector<Eigen::Vector3d>& ring) {
  std::vector<Eigen::Vector3d> r;
  for (const auto& p : ring) {
    if (!p.allFinite()) continue;
    if (!r.empty() && (p.head<2>() - r.back().head<2>()).norm() < 1e-6) continue;
    r.push_back(p);
  }
  while (r.size() > 1 && (r.front().head<2>() - r.back().head<2>()).norm() < 1e-6) r.pop_back();
  // Drop collinear vertices (repeat until stable).
  bool changed = true;
  while (changed && r.size() >= 3) {
    changed = false;
    for (std::size_t i = 0; i < r.size() && r.size() >= 3; ++i) {
      const auto& a = r[(i + r.size() - 1) % r.size()];
      const auto& b = r[i];
      const auto& c = r[(i + 1) % r.size()];
      const double len = (c - a).head<2>().norm() + 1e-12;
      if (std::abs(cross2(a, b, c)) / len < 1e-6) {
        r.erase(r.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
        break;
      }
    }
  }
  return r;
}

double signedArea(const std::vector<Eigen::Vector3d>& ring) {
  double a = 0.0;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const auto& p = ring[i];
    const auto& q = ring[(i + 1) % ring.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

std::vector<std::array<std::uint32_t, 3>> triangulate(const std::vector<Eigen::Vector3d>& ring) {
  std::vector<std::array<std::uint32_t, 3>> out;
  const std::size_t n = ring.size();
  if (n < 3 || std::abs(signedArea(ring)) < 1e-9) return out;
  std::vector<std::uint32_t> idx(n);
  for (std::size_t i = 0; i < n; ++i) idx[i] = static_cast<std::uint32_t>(i);
  if (signedArea(ring) < 0) std::reverse(idx.begin(), idx.end());
  // Ear clipping (Meisters' two-ears theorem): O(n^2), footprints are small.
  std::size_t guard = 0;
  while (idx.size() > 3 && guard < 4 * n * n) {
    bool clipped = false;
    for (std::size_t i = 0; i < idx.size(); ++i) {
      const std::uint32_t ia = idx[(i + idx.size() - 1) % idx.size()], ib = idx[i], ic = idx[(i + 1) % idx.size()];
      const auto &a = ring[ia], &b = ring[ib], &c = ring[ic];
      ++guard;
      if (cross2(a, b, c) <= 1e-12) continue;  // reflex or flat
      bool inside = false;
      for (std::uint32_t j : idx) {
        if (j == ia || j == ib || j == ic) continue;
        if (pointInTriangle(ring[j], a, b, c)) {
          inside = true;
          break;
        }
      }
      if (inside) continue;
      out.push_back({ia, ib, ic});
      idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
      break;
    }
    if (!clipped) {  // self-intersecting: fan the rest
      for (std::size_t i = 1; i + 1 < idx.size(); ++i) out.push_back({idx[0], idx[i], idx[i + 1]});
      return out;
    }
  }
  if (idx.size() == 3) out.push_back({idx[0], idx[1], idx[2]});
  return out;
}

bool Mesh::addPolygon(const std::vector<Eigen::Vector3d>& ring_in, double dz, core::FineClass cls, std::uint32_t inst) {
  const auto ring = cleanRing(ring_in);
  const auto tris = triangulate(ring);
  if (tris.empty()) return false;
  const auto base = static_cast<std::uint32_t>(vertices.size());
  for (const auto& p : ring) vertices.emplace_back(f(p + Eigen::Vector3d(0, 0, dz)));
  for (const auto& t : tris) {
    triangles.push_back({base + t[0], base + t[1], base + t[2]});
    label.push_back(static_cast<std::uint16_t>(cls));
    instance.push_back(inst);
  }
  return true;
}

bool Mesh::addExtrusion(const std::vector<Eigen::Vector3d>& ring_in, double z0, double z1, core::FineClass wall_cls,
                        core::FineClass roof_cls, std::uint32_t inst) {
  auto ring = cleanRing(ring_in);
  if (triangulate(ring).empty()) return false;
  double zmin = ring.front().z();
  for (const auto& p : ring) zmin = std::min(zmin, p.z());
  const float top = static_cast<float>(zmin + z1);
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const auto& p = ring[i];
    const auto& q = ring[(i + 1) % ring.size()];
    addQuad(V3(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z() + z0)),
            V3(static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z() + z0)),
            V3(static_cast<float>(q.x()), static_cast<float>(q.y()), top),
            V3(static_cast<float>(p.x()), static_cast<float>(p.y()), top), wall_cls, inst);
  }
  std::vector<Eigen::Vector3d> roof = ring;
  for (auto& p : roof) p.z() = zmin;
  return addPolygon(roof, z1, roof_cls, inst);
}

}  // namespace ogm::lidar
