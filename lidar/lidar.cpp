// Embree back end of lidar::World and lidar::Lidar (the only translation unit that
// includes Embree). Static world: one triangle geometry in its own scene, built once at
// high quality. Agents: one prototype mesh per (shape, size), built once; each frame every
// agent is an instance of its prototype at its box pose (two time steps when motion
// distortion is on: Embree motion blur), and only the top-level BVH over the static
// instance and the agent instances is rebuilt, at low quality. Sweeps trace 16-ray packets (4 columns x 4 rings)
// ordered by azimuth column, TBB-parallel over blocks of columns.
#include "lidar/lidar.hpp"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <optional>

#include "core/error.hpp"
#include "core/pose.hpp"
#include "lidar/agent_mesh.hpp"
#include "lidar/random.hpp"

namespace ogm::lidar {
namespace {

using core::FineClass;

// ---- RAII for Embree handles -------------------------------------------------------
struct DeviceRelease {
  void operator()(RTCDevice d) const { rtcReleaseDevice(d); }
};
struct SceneRelease {
  void operator()(RTCScene s) const { rtcReleaseScene(s); }
};
struct GeometryRelease {
  void operator()(RTCGeometry g) const { rtcReleaseGeometry(g); }
};
using DevicePtr = std::unique_ptr<RTCDeviceTy, DeviceRelease>;
using ScenePtr = std::unique_ptr<RTCSceneTy, SceneRelease>;
using GeometryPtr = std::unique_ptr<RTCGeometryTy, GeometryRelease>;

/// Records the first Embree error reported through the device callback.
struct ErrorSink {
  std::mutex m;
  std::string first;
  static void callback(void* user, RTCError code, const char* str) {
    auto* self = static_cast<ErrorSink*>(user);
    std::lock_guard<std::mutex> lock(self->m);
    if (self->first.empty())
      self->first = "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (str ? str : "");
  }
  void check(const char* what) {
    std::lock_guard<std::mutex> lock(m);
    if (!first.empty()) {
      const std::string msg = std::string(what) + " : " + first;
      first.clear();
      throw core::Error(msg);
    }
  }
};

constexpr unsigned kStaticInst = 0;  // top-scene geometry id of the static world; agents follow

double nowMs() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

/// Interpolated pose between two steps (linear position, shortest-way yaw).
struct Pose3 {
  double x = 0, y = 0, z = 0, yaw = 0;
};
Pose3 lerp(const Pose3& a, const Pose3& b, double s) {
  return {a.x + s * (b.x - a.x), a.y + s * (b.y - a.y), a.z + s * (b.z - a.z),
          a.yaw + s * core::wrapAngle(b.yaw - a.yaw)};
}

}  // namespace

// =====================================================================================
// World
// =====================================================================================

/// One low-poly agent mesh (by shape and size) in its own scene, built once and
/// instanced by every agent of that shape and size.
struct Prototype {
  ScenePtr scene;
  GeometryPtr geom;
  std::size_t triangles = 0;
};

struct World::Impl {
  ErrorSink errors;
  DevicePtr device;
  // Top scene: geometry 0 = instance of the static scene, 1..N = one instance per agent.
  ScenePtr static_scene, top;
  GeometryPtr static_geom, static_inst;
  std::optional<tbb::task_arena> arena;
  Mesh static_mesh;  // labels per primitive are read during tracing
  WorldMeshStats stats;
  std::map<std::array<std::int64_t, 4>, Prototype> prototypes;
  std::vector<GeometryPtr> pool;  // agent instances, attached as geometry i + 1
  std::vector<char> pool_enabled;
  std::vector<RTCScene> pool_scene;           // prototype each slot instances (set only when it changes)
  std::vector<unsigned> pool_steps;           // its time-step count (1, or 2 with motion blur)
  std::vector<std::uint16_t> agent_label;     // per top-scene geometry id - 1
  std::vector<std::uint32_t> agent_instance;  // per top-scene geometry id - 1
  std::size_t agent_triangles = 0;
  std::map<std::uint32_t, std::string> instances;
  std::map<std::string, std::uint32_t> assigned;  // SUMO id -> id for agents without one
  std::uint32_t next_free = 1;

  template <typename F>
  void run(F&& f) {
    if (arena) {
      arena->execute(f);
    } else {
      f();
    }
  }

  std::uint32_t instanceOf(const core::Agent& a) {
    std::uint32_t id = a.instance;
    if (id == 0) {
      auto it = assigned.find(a.id);
      if (it == assigned.end()) {
        while (instances.count(next_free)) ++next_free;
        it = assigned.emplace(a.id, next_free++).first;
      }
      id = it->second;
    }
    instances.try_emplace(id, a.id);
    return id;
  }

  const Prototype& prototype(const core::Agent& a) {
    const std::array<std::int64_t, 4> key = {static_cast<std::int64_t>(a.shape), std::llround(a.length * 1000.0),
                                             std::llround(a.width * 1000.0), std::llround(a.height * 1000.0)};
    auto it = prototypes.find(key);
    if (it != prototypes.end()) return it->second;
    const Mesh m = agentLocalMesh(a.shape, a.length, a.width, a.height, a.shape, 0);
    Prototype p;
    p.scene.reset(rtcNewScene(device.get()));
    rtcSetSceneBuildQuality(p.scene.get(), RTC_BUILD_QUALITY_HIGH);
    p.geom.reset(rtcNewGeometry(device.get(), RTC_GEOMETRY_TYPE_TRIANGLE));
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(p.geom.get(), RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), m.vertices.size()));
    if (v) std::memcpy(v, m.vertices.data(), m.vertices.size() * 3 * sizeof(float));
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(p.geom.get(), RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                               3 * sizeof(unsigned), m.triangles.size()));
    if (idx) std::memcpy(idx, m.triangles.data(), m.triangles.size() * 3 * sizeof(unsigned));
    rtcCommitGeometry(p.geom.get());
    rtcAttachGeometryByID(p.scene.get(), p.geom.get(), 0);
    rtcCommitScene(p.scene.get());
    p.triangles = m.triangles.size();
    return prototypes.emplace(key, std::move(p)).first->second;
  }

  static void transform(const core::Agent& a, float out[12]) {
    const float c = static_cast<float>(std::cos(a.yaw)), s = static_cast<float>(std::sin(a.yaw));
    const float m[12] = {
        c, s, 0, -s, c, 0, 0, 0, 1, static_cast<float>(a.x), static_cast<float>(a.y), static_cast<float>(a.z)};
    std::memcpy(out, m, sizeof(m));
  }

  // Agents: every agent is an instance of its prototype with its box pose (two poses,
  // t - 1 and t, when motion-blurred); the top-level BVH over them is rebuilt each frame
  // at low quality, the static world's BVH never.
  void setAgents(const core::WorldState& cur, const core::WorldState* prev, bool skip_ego) {
    std::map<std::string, const core::Agent*> before;
    if (prev) {
      for (const auto& a : prev->agents) before.emplace(a.id, &a);
    }
    agent_label.clear();
    agent_instance.clear();
    agent_triangles = 0;
    run([&] {
      std::size_t n = 0;
      for (const auto& a : cur.agents) {
        if (a.is_ego && skip_ego) continue;
        const Prototype& proto = prototype(a);
        if (n == pool.size()) {
          pool.emplace_back(rtcNewGeometry(device.get(), RTC_GEOMETRY_TYPE_INSTANCE));
          pool_enabled.push_back(1);
          pool_scene.push_back(nullptr);
          pool_steps.push_back(0);
          rtcAttachGeometryByID(top.get(), pool.back().get(), static_cast<unsigned>(n + 1));
        }
        RTCGeometry g = pool[n].get();
        // Slots keep their prototype and step count across frames (agents mostly keep
        // their order), so only the transforms change.
        if (pool_scene[n] != proto.scene.get()) {
          rtcSetGeometryInstancedScene(g, proto.scene.get());
          pool_scene[n] = proto.scene.get();
        }
        const unsigned steps = prev ? 2u : 1u;
        if (pool_steps[n] != steps) {
          rtcSetGeometryTimeStepCount(g, steps);
          pool_steps[n] = steps;
        }
        float t1[12];
        transform(a, t1);
        if (prev) {
          const auto it = before.find(a.id);
          float t0[12];
          transform(it != before.end() ? *it->second : a, t0);
          rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, t0);
          rtcSetGeometryTransform(g, 1, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, t1);
        } else {
          rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, t1);
        }
        rtcCommitGeometry(g);
        if (!pool_enabled[n]) {
          rtcEnableGeometry(g);
          pool_enabled[n] = 1;
        }
        agent_label.push_back(static_cast<std::uint16_t>(agentLabel(a)));
        agent_instance.push_back(instanceOf(a));
        agent_triangles += proto.triangles;
        ++n;
      }
      for (std::size_t i = n; i < pool.size(); ++i) {
        if (pool_enabled[i]) {
          rtcDisableGeometry(pool[i].get());
          pool_enabled[i] = 0;
        }
      }
      rtcCommitScene(top.get());
    });
    errors.check("lidar::World::setAgents(...)");
  }
};

World::World(const core::RoadGeometry& road, std::uint64_t seed, const WorldMeshOptions& opt, int threads)
    : impl_(std::make_unique<Impl>()) {
  auto& I = *impl_;
  if (threads > 0) I.arena.emplace(threads);
  I.static_mesh = buildStaticMesh(road, seed, opt, &I.stats);
  I.device.reset(rtcNewDevice(nullptr));
  if (!I.device) {
    throw core::Error("lidar::World : cannot create an Embree device (error " +
                      std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
  }
  rtcSetDeviceErrorFunction(I.device.get(), &ErrorSink::callback, &I.errors);
  I.run([&] {
    I.static_scene.reset(rtcNewScene(I.device.get()));
    rtcSetSceneBuildQuality(I.static_scene.get(), RTC_BUILD_QUALITY_HIGH);
    const Mesh& m = I.static_mesh;
    if (!m.triangles.empty()) {
      I.static_geom.reset(rtcNewGeometry(I.device.get(), RTC_GEOMETRY_TYPE_TRIANGLE));
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(I.static_geom.get(), RTC_BUFFER_TYPE_VERTEX, 0,
                                                            RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.vertices.size()));
      if (v) std::memcpy(v, m.vertices.data(), m.vertices.size() * 3 * sizeof(float));
      auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
          I.static_geom.get(), RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), m.triangles.size()));
      if (idx) std::memcpy(idx, m.triangles.data(), m.triangles.size() * 3 * sizeof(unsigned));
      rtcSetGeometryBuildQuality(I.static_geom.get(), RTC_BUILD_QUALITY_HIGH);
      rtcCommitGeometry(I.static_geom.get());
      rtcAttachGeometryByID(I.static_scene.get(), I.static_geom.get(), 0);
    }
    rtcCommitScene(I.static_scene.get());

    I.top.reset(rtcNewScene(I.device.get()));
    rtcSetSceneFlags(I.top.get(), RTC_SCENE_FLAG_DYNAMIC);
    rtcSetSceneBuildQuality(I.top.get(), RTC_BUILD_QUALITY_LOW);
    const float identity[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    I.static_inst.reset(rtcNewGeometry(I.device.get(), RTC_GEOMETRY_TYPE_INSTANCE));
    rtcSetGeometryInstancedScene(I.static_inst.get(), I.static_scene.get());
    rtcSetGeometryTransform(I.static_inst.get(), 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, identity);
    rtcCommitGeometry(I.static_inst.get());
    rtcAttachGeometryByID(I.top.get(), I.static_inst.get(), kStaticInst);
    rtcCommitScene(I.top.get());
  });
  I.errors.check("lidar::World(...)");
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

void World::setAgents(const core::WorldState& cur, const core::WorldState* prev, bool skip_ego) {
  impl_->setAgents(cur, prev, skip_ego);
}

World::Hit World::castRay(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tmax, float time) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray.org_x = o.x();
  rh.ray.org_y = o.y();
  rh.ray.org_z = o.z();
  rh.ray.dir_x = d.x();
  rh.ray.dir_y = d.y();
  rh.ray.dir_z = d.z();
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = tmax;
  rh.ray.time = time;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->top.get(), &ctx, &rh);
  Hit h;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
  h.hit = true;
  h.t = rh.ray.tfar;
  if (rh.hit.instID[0] == kStaticInst) {
    h.label = static_cast<FineClass>(impl_->static_mesh.label[rh.hit.primID]);
  } else {
    h.label = static_cast<FineClass>(impl_->agent_label[rh.hit.instID[0] - 1]);
    h.instance = impl_->agent_instance[rh.hit.instID[0] - 1];
  }
  h.normal = Eigen::Vector3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z).normalized();
  return h;
}

const WorldMeshStats& World::stats() const { return impl_->stats; }
std::size_t World::staticTriangles() const { return impl_->static_mesh.triangles.size(); }
std::size_t World::agentTriangles() const { return impl_->agent_triangles; }
const std::map<std::uint32_t, std::string>& World::instances() const { return impl_->instances; }

// =====================================================================================
// Lidar
// =====================================================================================

float reflectivity(FineClass c) {
  switch (c) {
    case FineClass::kCar:
    case FineClass::kTruck:
    case FineClass::kBus:
    case FineClass::kOtherVehicle:
    case FineClass::kEgo:
      return 0.45f;
    case FineClass::kMotorcyclist:
    case FineClass::kBicyclist:
    case FineClass::kPedestrian:
      return 0.35f;
    case FineClass::kSign:
      return 0.95f;  // retro-reflective
    case FineClass::kTrafficLight:
      return 0.4f;
    case FineClass::kPole:
      return 0.35f;
    case FineClass::kConstructionCone:
      return 0.8f;
    case FineClass::kBicycle:
    case FineClass::kMotorcycle:
      return 0.4f;
    case FineClass::kBuilding:
      return 0.3f;
    case FineClass::kVegetation:
      return 0.55f;  // chlorophyll is bright in the near infrared
    case FineClass::kTreeTrunk:
      return 0.3f;
    case FineClass::kCurb:
      return 0.3f;
    case FineClass::kRoad:
      return 0.12f;
    case FineClass::kLaneMarker:
      return 0.75f;
    case FineClass::kOtherGround:
      return 0.25f;
    case FineClass::kWalkable:
      return 0.3f;
    case FineClass::kSidewalk:
      return 0.25f;
    case FineClass::kUndefined:
      return 0.2f;
  }
  return 0.2f;
}

namespace {

constexpr int kPacketCols = 4, kPacketRings = 4;  // 16-ray packets: 4 columns x 4 rings
constexpr int kBlockCols = 32;                    // columns per TBB task

/// Per-column firing state: ray time, world origin and rotation (sensor -> world), and
/// the affine map from sensor-frame ray vectors to the ego frame at the frame time.
struct ColumnState {
  float time;
  float ox, oy, oz;
  float W[9];  // row-major sensor -> world
  float A[9];  // row-major sensor -> ego(t)
  float b[3];  // sensor origin in ego(t)
  float dt;    // time offset [s]
};

/// A staged hit (t < 0: none).
struct Staged {
  float t;
  float cosi;
  std::uint32_t instance;
  std::uint16_t label;
};

/// Per-thread staging buffer.
std::vector<Staged>& staging() {
  thread_local std::vector<Staged> v;
  return v;
}

/// One block's returns in column-then-ring order, already in their final form (ego-frame
/// point, intensity, labels): writing the cloud is then one contiguous copy per field.
struct BlockOut {
  std::vector<float> x, y, z, intensity, range, time_offset;
  std::vector<std::uint16_t> label, ring, column;
  std::vector<std::uint32_t> instance;
  std::size_t n = 0;
  void reserve(std::size_t cap) {
    for (auto* v : {&x, &y, &z, &intensity, &range, &time_offset}) v->resize(cap);
    for (auto* v : {&label, &ring, &column}) v->resize(cap);
    instance.resize(cap);
  }
};

Eigen::Matrix3d rotZ(double yaw) { return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

}  // namespace

struct Lidar::Impl {
  Sensor sensor;
  World world;
  std::uint64_t seed;
  SweepStats stats;
  std::vector<ColumnState> columns;
  std::vector<BlockOut> blocks;
  std::vector<float> refl;
  float cos_grazing = 0.0f;
  double grazing_rad = 0.0;

  Impl(const core::RoadGeometry& road, const core::SensorConfig& cfg, std::uint64_t s, const LidarOptions& opt)
      : sensor(cfg), world(road, s, opt.world, opt.threads), seed(s) {
    columns.resize(static_cast<std::size_t>(sensor.columns()));
    const int nblocks = (sensor.columns() + kBlockCols - 1) / kBlockCols;
    blocks.resize(static_cast<std::size_t>(nblocks));
    for (auto& b : blocks) b.reserve(static_cast<std::size_t>(kBlockCols) * sensor.beams());
    for (int c = 0; c < core::kNumFineClasses; ++c) refl.push_back(reflectivity(static_cast<FineClass>(c)));
    grazing_rad = cfg.grazing_angle_deg * core::kPi / 180.0;
    cos_grazing = static_cast<float>(std::cos(grazing_rad));
  }

  World::Impl& W() { return *world.impl_; }

  /// Fill `columns` for this frame; returns whether the ego body must be left out.
  bool prepare(const core::WorldState& prev, const core::WorldState& cur) {
    const core::Agent& ego = cur.egoAgent();
    const auto& cfg = sensor.config();
    const Eigen::Isometry3d& mount = sensor.mount();
    const Pose3 pose_t{cur.ego.x, cur.ego.y, cur.ego_z, cur.ego.yaw};
    Pose3 pose_prev = pose_t;
    const bool motion = cfg.motion_distortion && prev.time < cur.time && prev.ego_id == cur.ego_id;
    if (motion) pose_prev = {prev.ego.x, prev.ego.y, prev.ego_z, prev.ego.yaw};
    const Eigen::Matrix3d Rt = rotZ(pose_t.yaw);
    const Eigen::Vector3d ot(pose_t.x, pose_t.y, pose_t.z);
    const double span = motion ? cur.time - prev.time : 1.0;
    auto state = [&](const Pose3& p, double alpha, double dt, ColumnState& s) {
      const Eigen::Matrix3d Re = rotZ(p.yaw);
      const Eigen::Matrix3d Wm = Re * mount.linear();
      const Eigen::Vector3d o = Eigen::Vector3d(p.x, p.y, p.z) + Re * mount.translation();
      const Eigen::Matrix3d A = Rt.transpose() * Wm;
      const Eigen::Vector3d b = Rt.transpose() * (o - ot);
      s.time = static_cast<float>(alpha);
      s.ox = static_cast<float>(o.x());
      s.oy = static_cast<float>(o.y());
      s.oz = static_cast<float>(o.z());
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          s.W[3 * i + j] = static_cast<float>(Wm(i, j));
          s.A[3 * i + j] = static_cast<float>(A(i, j));
        }
        s.b[i] = static_cast<float>(b(i));
      }
      s.dt = static_cast<float>(dt);
    };
    if (motion) {
      for (int c = 0; c < sensor.columns(); ++c) {
        const double dt = sensor.columnTimeOffset(c);
        const double alpha = std::clamp((cur.time + dt - prev.time) / span, 0.0, 1.0);
        state(lerp(pose_prev, pose_t, alpha), alpha, dt, columns[static_cast<std::size_t>(c)]);
      }
    } else {  // every column fires from the pose at t
      state(pose_t, 1.0, 0.0, columns[0]);
      std::fill(columns.begin() + 1, columns.end(), columns[0]);
    }
    // A sensor inside the ego's own box (e.g. a truck with the default mount) would see
    // only the inside of the ego: leave the body out then.
    const Eigen::Vector3d m = mount.translation();
    const bool inside = std::abs(m.x()) < 0.5 * ego.length && std::abs(m.y()) < 0.5 * ego.width && m.z() < ego.height;
    W().setAgents(cur, motion ? &prev : nullptr, inside);
    return motion;
  }

  /// One 16-ray packet: kPacketCols columns from `cb` (below `c1`) x kPacketRings rings
  /// from `rb`, rays from each column's firing state; lanes past the block's last
  /// column or the last ring are invalid.
  void fillPacket(int cb, int c1, int rb, float max_r, RTCRayHit16& rh, int* valid) const {
    const int beams = sensor.beams();
    const auto& ce = sensor.cosElevation();
    const auto& se = sensor.sinElevation();
    const auto& ca = sensor.cosAzimuth();
    const auto& sa = sensor.sinAzimuth();
    for (int k = 0; k < 16; ++k) {
      const int c = cb + k / kPacketRings, r = rb + k % kPacketRings;
      const bool ok = c < c1 && r < beams;
      valid[k] = ok ? -1 : 0;
      const int cc = ok ? c : cb, rr = ok ? r : rb;
      const ColumnState& s = columns[static_cast<std::size_t>(cc)];
      const float x = ce[static_cast<std::size_t>(rr)] * ca[static_cast<std::size_t>(cc)];
      const float y = ce[static_cast<std::size_t>(rr)] * sa[static_cast<std::size_t>(cc)];
      const float z = se[static_cast<std::size_t>(rr)];
      rh.ray.org_x[k] = s.ox;
      rh.ray.org_y[k] = s.oy;
      rh.ray.org_z[k] = s.oz;
      rh.ray.dir_x[k] = s.W[0] * x + s.W[1] * y + s.W[2] * z;
      rh.ray.dir_y[k] = s.W[3] * x + s.W[4] * y + s.W[5] * z;
      rh.ray.dir_z[k] = s.W[6] * x + s.W[7] * y + s.W[8] * z;
      rh.ray.tnear[k] = 0.0f;
      rh.ray.tfar[k] = max_r;
      rh.ray.time[k] = s.time;
      rh.ray.mask[k] = 0xFFFFFFFFu;
      rh.ray.id[k] = static_cast<unsigned>(k);
      rh.ray.flags[k] = 0;
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
  }

  /// Trace one block of columns [c0, c1) into `out`.
  void traceBlock(int c0, int c1, std::uint64_t frame_key, BlockOut& out) {
    const auto& cfg = sensor.config();
    const int beams = sensor.beams();
    const auto& ce = sensor.cosElevation();
    const auto& se = sensor.sinElevation();
    const auto& ca = sensor.cosAzimuth();
    const auto& sa = sensor.sinAzimuth();
    const float min_r = static_cast<float>(cfg.min_range_m), max_r = static_cast<float>(cfg.max_range_m);
    const bool noise = cfg.range_noise && cfg.range_noise_stddev_m > 0.0, drop = cfg.dropout && cfg.dropout_rate > 0.0,
               graze = cfg.grazing_dropout, inten = cfg.intensity_model;
    const float sigma = static_cast<float>(cfg.range_noise_stddev_m);
    const double rate = cfg.dropout_rate;
    const auto* slabel = W().static_mesh.label.data();
    const auto* alabel = W().agent_label.data();
    const auto* ainst = W().agent_instance.data();
    RTCScene scene = W().top.get();
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    // Hits of one group of kPacketCols columns, staged so that the output is ordered by
    // column, then ring, whatever the packet shape.
    auto& st = staging();
    st.resize(static_cast<std::size_t>(kPacketCols) * beams);
    std::size_t n = 0;
    for (int cb = c0; cb < c1; cb += kPacketCols) {
      const int gcols = std::min(kPacketCols, c1 - cb);
      for (int rb = 0; rb < beams; rb += kPacketRings) {
        fillPacket(cb, c1, rb, max_r, rh, valid);
        rtcIntersect16(valid, scene, &ctx, &rh);
        // cos(incidence) of all 16 lanes at once (branch-free, so it vectorises; lanes
        // without a hit are ignored below).
        alignas(64) float cosv[16];
        if (inten || graze) {
          for (int k = 0; k < 16; ++k) {
            const float nx = rh.hit.Ng_x[k], ny = rh.hit.Ng_y[k], nz = rh.hit.Ng_z[k];
            const float nn2 = nx * nx + ny * ny + nz * nz;
            const float dot = std::abs(nx * rh.ray.dir_x[k] + ny * rh.ray.dir_y[k] + nz * rh.ray.dir_z[k]);
            const float c = dot / std::sqrt(std::max(nn2, 1e-30f));
            cosv[k] = nn2 > 0.0f ? c : 1.0f;
          }
        }
        for (int k = 0; k < 16; ++k) {
          if (!valid[k]) continue;
          const int gc = k / kPacketRings, r = rb + k % kPacketRings;
          Staged& h = st[static_cast<std::size_t>(gc * beams + r)];
          h.t = -1.0f;
          if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) continue;
          h.t = rh.ray.tfar[k];
          if (rh.hit.instID[0][k] == kStaticInst) {
            h.label = slabel[rh.hit.primID[k]];
            h.instance = 0;
          } else {
            h.label = alabel[rh.hit.instID[0][k] - 1];
            h.instance = ainst[rh.hit.instID[0][k] - 1];
          }
          h.cosi = (inten || graze) ? cosv[k] : 1.0f;
        }
      }
      for (int gc = 0; gc < gcols; ++gc) {
        const int c = cb + gc;
        // Loop invariants of a column: its firing state and azimuth.
        const ColumnState& s = columns[static_cast<std::size_t>(c)];
        const float cac = ca[static_cast<std::size_t>(c)], sac = sa[static_cast<std::size_t>(c)];
        const Staged* hc = st.data() + static_cast<std::size_t>(gc) * beams;
        for (int r = 0; r < beams; ++r) {
          const Staged& h = hc[r];
          float t = h.t;
          if (t < min_r) continue;  // no hit (t < 0) or closer than the minimum range
          const float cosi = h.cosi;
          if (noise || drop || graze) {
            // Counter-based noise: a pure function of (seed, frame, ray).
            const std::uint64_t key =
                hashKeys(frame_key, static_cast<std::uint64_t>(c) * 4096u + static_cast<std::uint64_t>(r));
            if (drop && toUnit(key) < rate) continue;
            if (graze && cosi < cos_grazing) {
              const double inc = std::acos(std::clamp(static_cast<double>(cosi), 0.0, 1.0));
              const double p = (inc - grazing_rad) / (0.5 * core::kPi - grazing_rad);
              if (toUnit(mix64(key ^ 0xA5A5A5A5ull)) < p) continue;
            }
            if (noise) {
              // Box-Muller from two independent uniforms.
              const double u1 = std::max(toUnit(mix64(key + 1)), 1e-300), u2 = toUnit(mix64(key + 2));
              t += sigma * static_cast<float>(std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * core::kPi * u2));
              if (t < min_r || t > max_r) continue;
            }
          }
          // Sensor-frame return, then the column's affine map into the ego frame at t.
          const float tc = t * ce[static_cast<std::size_t>(r)];
          const float vx = tc * cac, vy = tc * sac, vz = t * se[static_cast<std::size_t>(r)];
          out.x[n] = s.A[0] * vx + s.A[1] * vy + s.A[2] * vz + s.b[0];
          out.y[n] = s.A[3] * vx + s.A[4] * vy + s.A[5] * vz + s.b[1];
          out.z[n] = s.A[6] * vx + s.A[7] * vy + s.A[8] * vz + s.b[2];
          out.intensity[n] = inten ? std::min(1.0f, refl[h.label] * cosi) : 0.0f;
          out.range[n] = t;
          out.time_offset[n] = s.dt;
          out.label[n] = h.label;
          out.ring[n] = static_cast<std::uint16_t>(r);
          out.column[n] = static_cast<std::uint16_t>(c);
          out.instance[n] = h.instance;
          ++n;
        }
      }
    }
    out.n = n;
  }

  /// Copy one block's returns into the cloud at `o`.
  static void writeBlock(const BlockOut& B, std::size_t o, core::LabeledCloud& cloud) {
    auto put = [&](const auto& from, auto& to) { std::copy_n(from.data(), B.n, to.data() + o); };
    put(B.x, cloud.x);
    put(B.y, cloud.y);
    put(B.z, cloud.z);
    put(B.intensity, cloud.intensity);
    put(B.range, cloud.range);
    put(B.time_offset, cloud.time_offset);
    put(B.label, cloud.label);
    put(B.ring, cloud.ring);
    put(B.column, cloud.column);
    put(B.instance, cloud.instance);
  }

  void sweep(const core::WorldState& prev, const core::WorldState& cur, core::LabeledCloud& cloud) {
    const double t0 = nowMs();
    prepare(prev, cur);
    const double t1 = nowMs();
    const std::uint64_t frame_key =
        hashKeys(seed, static_cast<std::uint64_t>(static_cast<std::int64_t>(cur.step)), 0x11DA5);
    const int ncols = sensor.columns();
    const int nb = static_cast<int>(blocks.size());
    cloud.timestamp = cur.time;
    W().run([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, nb, 1), [&](const tbb::blocked_range<int>& rg) {
        for (int b = rg.begin(); b < rg.end(); ++b) {
          traceBlock(b * kBlockCols, std::min(ncols, (b + 1) * kBlockCols), frame_key,
                     blocks[static_cast<std::size_t>(b)]);
        }
      });
      std::vector<std::size_t> off(blocks.size() + 1, 0);
      for (std::size_t b = 0; b < blocks.size(); ++b) off[b + 1] = off[b] + blocks[b].n;
      const std::size_t total = off.back();
      // Reused buffers keep their contents: only growth is zero-filled.
      for (auto* v : {&cloud.x, &cloud.y, &cloud.z, &cloud.intensity, &cloud.range, &cloud.time_offset})
        v->resize(total);
      cloud.label.resize(total);
      cloud.ring.resize(total);
      cloud.column.resize(total);
      cloud.instance.resize(total);
      tbb::parallel_for(tbb::blocked_range<int>(0, nb, 2), [&](const tbb::blocked_range<int>& rg) {
        for (int b = rg.begin(); b < rg.end(); ++b)
          writeBlock(blocks[static_cast<std::size_t>(b)], off[static_cast<std::size_t>(b)], cloud);
      });
    });
    const double t2 = nowMs();
    stats.update_ms = t1 - t0;
    stats.trace_ms = t2 - t1;
    stats.total_ms = t2 - t0;
    stats.rays = static_cast<std::size_t>(sensor.rays());
    stats.points = cloud.size();
  }

  std::size_t traceBare() {
    // Same packets and rays as traceBlock (origins, directions, times from the last
    // prepare()), no labels, no noise, no output: the floor a sweep is measured against.
    const int beams = sensor.beams(), ncols = sensor.columns();
    const int nb = static_cast<int>(blocks.size());
    const float max_r = static_cast<float>(sensor.config().max_range_m);
    RTCScene scene = W().top.get();
    std::vector<std::size_t> hits(blocks.size(), 0);
    W().run([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, nb, 1), [&](const tbb::blocked_range<int>& rg) {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        alignas(64) RTCRayHit16 rh;
        alignas(64) int valid[16];
        for (int b = rg.begin(); b < rg.end(); ++b) {
          const int c0 = b * kBlockCols, c1 = std::min(ncols, (b + 1) * kBlockCols);
          std::size_t h = 0;
          for (int cb = c0; cb < c1; cb += kPacketCols) {
            for (int rb = 0; rb < beams; rb += kPacketRings) {
              fillPacket(cb, c1, rb, max_r, rh, valid);
              rtcIntersect16(valid, scene, &ctx, &rh);
              for (int k = 0; k < 16; ++k) h += (valid[k] && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID) ? 1 : 0;
            }
          }
          hits[static_cast<std::size_t>(b)] = h;
        }
      });
    });
    std::size_t total = 0;
    for (auto h : hits) total += h;
    return total;
  }
};

Lidar::Lidar(const core::RoadGeometry& road, const core::SensorConfig& sensor, std::uint64_t seed,
             const LidarOptions& opt)
    : impl_(std::make_unique<Impl>(road, sensor, seed, opt)) {}
Lidar::~Lidar() = default;
Lidar::Lidar(Lidar&&) noexcept = default;
Lidar& Lidar::operator=(Lidar&&) noexcept = default;

core::LabeledCloud Lidar::sweep(const core::WorldState& prev, const core::WorldState& cur) {
  core::LabeledCloud c;
  impl_->sweep(prev, cur, c);
  return c;
}
void Lidar::sweep(const core::WorldState& prev, const core::WorldState& cur, core::LabeledCloud& out) {
  impl_->sweep(prev, cur, out);
}
std::size_t Lidar::traceBare() { return impl_->traceBare(); }
const Sensor& Lidar::sensor() const { return impl_->sensor; }
const World& Lidar::world() const { return impl_->world; }
const std::map<std::uint32_t, std::string>& Lidar::instances() const { return impl_->world.instances(); }
const SweepStats& Lidar::lastStats() const { return impl_->stats; }

}  // namespace ogm::lidar
