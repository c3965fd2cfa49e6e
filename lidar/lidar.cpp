// Embree back end of lidar::World and lidar::Lidar (the only translation unit that
// includes Embree). Static world: one triangle geometry in its own scene, built once at
// high quality. Agents: one prototype mesh per (shape, size), built once; each frame every
// agent is an instance of its prototype at its box pose (two time steps when motion
// distortion is on: Embree motion blur), and only the top-level BVH over the static
// instance and the agent instances is rebuilt, at low quality. Sweeps trace 16-ray packets (4 columns x 4 rings)
// ordered by azimuth column, TBB-parallel over blocks of columns.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ < 13
// GCC 12 warns about the _mm512_undefined_* inside its own AVX-512 intrinsics (GCC bug
// 105593); the state must be set before the first include of <immintrin.h> (via TBB).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "lidar/lidar.hpp"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>  // _mm_pause; the AVX-512 kernels below
#endif
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define OGM_LIDAR_AVX512 1
// The AVX-512 kernels of the sweep (chosen at run time where the CPU has them); the
// library is built with -ffp-contract=off, so they compute bit for bit what the portable
// path computes.
#define OGM_AVX512 __attribute__((target("avx512f,avx512bw,avx512vl,avx512dq")))
#endif
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>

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

/// One block's rays after tracing, in column-then-ring order (column j of the block at
/// j * stride16, stride16 = beams rounded up to 16): per ray the range, intensity, label
/// and instance, and per column and 16 rings a bit mask of the rays that gave a return.
/// The cloud is written straight from here (emit), the points computed on the way.
struct Stage {
  int block = -1;
  std::size_t count = 0;  // returns in the block
  std::vector<float> range, intensity;
  std::vector<std::uint32_t> label32, instance;
  std::vector<std::uint16_t> keep16;
  void resize(std::size_t rays, std::size_t masks) {
    range.resize(rays);
    intensity.resize(rays);
    label32.resize(rays);
    instance.resize(rays);
    keep16.assign(masks, 0);
  }
};

/// The cloud's output arrays from return `o` on, and a stage's inputs, as plain pointers:
/// the emitters unpack them into locals, so their stores cannot alias the vectors' members.
struct EmitPointers {
  float *x, *y, *z, *intensity, *range, *time;
  std::uint16_t *label, *ring, *column;
  std::uint32_t* instance;
  const float *s_range, *s_intensity;
  const std::uint32_t *s_label, *s_instance;
  const std::uint16_t* s_keep;
};

EmitPointers emitPointers(core::LabeledCloud& c, std::size_t o, const Stage& S) {
  return {c.x.data() + o,      c.y.data() + o,           c.z.data() + o,     c.intensity.data() + o,
          c.range.data() + o,  c.time_offset.data() + o, c.label.data() + o, c.ring.data() + o,
          c.column.data() + o, c.instance.data() + o,    S.range.data(),     S.intensity.data(),
          S.label32.data(),    S.instance.data(),        S.keep16.data()};
}

/// Per-thread stages (kept across sweeps; a thread holds as many as it has blocks traced
/// ahead of the first whose place in the cloud is not yet known: mostly one or two).
std::deque<Stage>& stages() {
  thread_local std::deque<Stage> v;
  return v;
}

/// The order of the blocks in the cloud: each block's offset is the sum of the returns
/// of the blocks before it; `frontier` = number of blocks whose offset is known.
struct BlockOrder {
  std::atomic<int> ticket{0};
  std::atomic<int> frontier{0};
  std::mutex m;
  std::vector<std::size_t> count, off;
  std::vector<char> done;
  void reset(int nb) {
    ticket.store(0);
    frontier.store(0);
    count.assign(static_cast<std::size_t>(nb), 0);
    off.assign(static_cast<std::size_t>(nb) + 1, 0);
    done.assign(static_cast<std::size_t>(nb), 0);
  }
  /// Block `b` has `n` returns; advances the frontier as far as the counts allow.
  void publish(int b, std::size_t n) {
    std::lock_guard<std::mutex> lock(m);
    count[static_cast<std::size_t>(b)] = n;
    done[static_cast<std::size_t>(b)] = 1;
    int f = frontier.load(std::memory_order_relaxed);
    const int nb = static_cast<int>(done.size());
    while (f < nb && done[static_cast<std::size_t>(f)]) {
      off[static_cast<std::size_t>(f) + 1] = off[static_cast<std::size_t>(f)] + count[static_cast<std::size_t>(f)];
      ++f;
    }
    frontier.store(f, std::memory_order_release);
  }
};

#ifdef OGM_LIDAR_AVX512
bool cpuHasAvx512() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
         __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512dq");
}
#endif

Eigen::Matrix3d rotZ(double yaw) { return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

}  // namespace

struct Lidar::Impl {
  Sensor sensor;
  World world;
  std::uint64_t seed;
  SweepStats stats;
  std::vector<ColumnState> columns;
  int nblocks = 0;
  std::vector<std::uint32_t> inst_instance;  // per top-scene instance id
  BlockOrder order;
  std::vector<float> refl;
  bool avx512 = false;                        // AVX-512 kernels (CPU has them, options allow)
  int stride16 = 0;                           // staged rays per column: beams rounded up to 16
  std::vector<float> ce16, se16;              // cos / sin elevation per ring, padded to stride16
  std::vector<std::uint32_t> static_label32;  // static world's labels per triangle (at least one entry)
  std::vector<std::uint32_t> inst_label32;    // label per top-scene instance id (0: static world, unused)
  float cos_grazing = 0.0f;
  double grazing_rad = 0.0;

  Impl(const core::RoadGeometry& road, const core::SensorConfig& cfg, std::uint64_t s, const LidarOptions& opt)
      : sensor(cfg), world(road, s, opt.world, opt.threads), seed(s) {
    columns.resize(static_cast<std::size_t>(sensor.columns()));
    nblocks = (sensor.columns() + kBlockCols - 1) / kBlockCols;
    stride16 = (sensor.beams() + 15) / 16 * 16;
    ce16.assign(static_cast<std::size_t>(stride16), 0.0f);
    se16.assign(static_cast<std::size_t>(stride16), 0.0f);
    std::copy(sensor.cosElevation().begin(), sensor.cosElevation().end(), ce16.begin());
    std::copy(sensor.sinElevation().begin(), sensor.sinElevation().end(), se16.begin());
    const auto& sl = W().static_mesh.label;
    static_label32.assign(sl.begin(), sl.end());
    if (static_label32.empty()) static_label32.push_back(0);
#ifdef OGM_LIDAR_AVX512
    // The kernels cover the default configuration; noise and drop-out take the portable path.
    avx512 = opt.simd && cpuHasAvx512() && !(cfg.range_noise && cfg.range_noise_stddev_m > 0.0) &&
             !(cfg.dropout && cfg.dropout_rate > 0.0) && !cfg.grazing_dropout;
#endif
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

  /// Trace one block of columns [c0, c1) into `S` (see Stage): the portable path, and the
  /// only one for range noise and drop-out.
  void traceBlock(int c0, int c1, std::uint64_t frame_key, Stage& S) {
    const auto& cfg = sensor.config();
    const int beams = sensor.beams();
    const float min_r = static_cast<float>(cfg.min_range_m), max_r = static_cast<float>(cfg.max_range_m);
    const bool noise = cfg.range_noise && cfg.range_noise_stddev_m > 0.0, drop = cfg.dropout && cfg.dropout_rate > 0.0,
               graze = cfg.grazing_dropout, inten = cfg.intensity_model;
    const bool options = noise || drop || graze;
    const float sigma = static_cast<float>(cfg.range_noise_stddev_m);
    const double rate = cfg.dropout_rate;
    const auto* slabel = static_label32.data();
    const auto* ilabel = inst_label32.data();
    const auto* iinst = inst_instance.data();
    const float* rf = refl.data();
    RTCScene scene = W().top.get();
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    alignas(64) float tv[16], cosv[16], iv[16];
    alignas(64) int keep[16];
    alignas(64) std::uint32_t lab[16];
    alignas(64) std::uint32_t ins[16];
    const std::size_t st = static_cast<std::size_t>(stride16), chunks = st / 16;
    S.resize(static_cast<std::size_t>(kBlockCols) * st, static_cast<std::size_t>(kBlockCols) * chunks);
    std::size_t count = 0;
    for (int cb = c0; cb < c1; cb += kPacketCols) {
      const int gcols = std::min(kPacketCols, c1 - cb);
      for (int rb = 0; rb < beams; rb += kPacketRings) {
        fillPacket(cb, c1, rb, max_r, rh, valid);
        rtcIntersect16(valid, scene, &ctx, &rh);
        // Branch-free over the 16 lanes (vectorised): which lanes give a return, their
        // range, and cos(incidence); lanes without one are computed and then ignored.
        for (int k = 0; k < 16; ++k) {
          const float t = rh.ray.tfar[k];
          tv[k] = t;
          keep[k] = (valid[k] != 0) & (rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID) & !(t < min_r);
        }
        if (inten || graze) {
          for (int k = 0; k < 16; ++k) {
            const float nx = rh.hit.Ng_x[k], ny = rh.hit.Ng_y[k], nz = rh.hit.Ng_z[k];
            const float nn2 = nx * nx + ny * ny + nz * nz;
            const float dot = std::abs(nx * rh.ray.dir_x[k] + ny * rh.ray.dir_y[k] + nz * rh.ray.dir_z[k]);
            const float c = dot / std::sqrt(std::max(nn2, 1e-30f));
            cosv[k] = nn2 > 0.0f ? c : 1.0f;
          }
        } else {
          for (int k = 0; k < 16; ++k) cosv[k] = 1.0f;
        }
        // Labels through flat tables: the static world's per-triangle labels, or the
        // instance's label and id (lanes without a return read entry 0).
        for (int k = 0; k < 16; ++k) {
          const unsigned inst = keep[k] ? rh.hit.instID[0][k] : 0u;
          const unsigned prim = keep[k] && inst == kStaticInst ? rh.hit.primID[k] : 0u;
          const std::uint32_t l = inst == kStaticInst ? slabel[prim] : ilabel[inst];
          lab[k] = l;
          ins[k] = iinst[inst];
          iv[k] = inten ? std::min(1.0f, rf[l] * cosv[k]) : 0.0f;
        }
        if (options) {
          for (int k = 0; k < 16; ++k) {
            if (!keep[k]) continue;
            const int c = cb + k / kPacketRings, r = rb + k % kPacketRings;
            const float cosi = cosv[k];
            float t = tv[k];
            keep[k] = 0;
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
            tv[k] = t;
            keep[k] = 1;
          }
        }
        // Lanes 4 gc .. 4 gc + 3 are rings rb .. rb + 3 of column cb + gc (the point
        // itself is computed when the block is written, see emit).
        for (int gc = 0; gc < gcols; ++gc) {
          const std::size_t o = static_cast<std::size_t>(cb - c0 + gc) * st + static_cast<std::size_t>(rb);
          std::uint16_t& K =
              S.keep16[static_cast<std::size_t>(cb - c0 + gc) * chunks + static_cast<std::size_t>(rb) / 16];
          for (int i = 0; i < kPacketRings; ++i) {
            const int k = gc * kPacketRings + i;
            S.range[o + static_cast<std::size_t>(i)] = tv[k];
            S.intensity[o + static_cast<std::size_t>(i)] = iv[k];
            S.label32[o + static_cast<std::size_t>(i)] = lab[k];
            S.instance[o + static_cast<std::size_t>(i)] = ins[k];
            K = static_cast<std::uint16_t>(K | (static_cast<unsigned>(keep[k] != 0) << ((rb + i) & 15)));
            count += static_cast<std::size_t>(keep[k] != 0);
          }
        }
      }
    }
    S.count = count;
  }

  /// Write block `S` (columns [c0, c1)) into the cloud from index `o`: its returns in
  /// column-then-ring order, each ego-frame point from the sensor-frame return through
  /// the column's affine map into the ego frame at the frame time.
  void emit(const Stage& S, int c0, int c1, std::size_t o, core::LabeledCloud& cloud) const {
    const std::size_t st = static_cast<std::size_t>(stride16), chunks = st / 16;
    const int beams = sensor.beams();
    const float* ca = sensor.cosAzimuth().data();
    const float* sa = sensor.sinAzimuth().data();
    const float* ce = ce16.data();
    const float* se = se16.data();
    // Everything in locals: the float stores could otherwise alias the column state.
    const auto [X, Y, Z, I, R, T, L, G, C, N, sr, si, sl, sn, sk] = emitPointers(cloud, o, S);
    std::size_t n = 0;
    for (int c = c0; c < c1; ++c) {
      const ColumnState& s = columns[static_cast<std::size_t>(c)];
      const float a0 = s.A[0], a1 = s.A[1], a2 = s.A[2], a3 = s.A[3], a4 = s.A[4], a5 = s.A[5], a6 = s.A[6],
                  a7 = s.A[7], a8 = s.A[8], b0 = s.b[0], b1 = s.b[1], b2 = s.b[2], dt = s.dt;
      const float cac = ca[c], sac = sa[c];
      const std::uint16_t col = static_cast<std::uint16_t>(c);
      const std::size_t j = static_cast<std::size_t>(c - c0);
      for (int r = 0; r < beams; ++r) {
        if (!((sk[j * chunks + static_cast<std::size_t>(r) / 16] >> (r & 15)) & 1u)) continue;
        const std::size_t i = j * st + static_cast<std::size_t>(r);
        const float t = sr[i];
        const float tc = t * ce[r];
        const float vx = tc * cac, vy = tc * sac, vz = t * se[r];
        X[n] = a0 * vx + a1 * vy + a2 * vz + b0;
        Y[n] = a3 * vx + a4 * vy + a5 * vz + b1;
        Z[n] = a6 * vx + a7 * vy + a8 * vz + b2;
        I[n] = si[i];
        R[n] = t;
        T[n] = dt;
        L[n] = static_cast<std::uint16_t>(sl[i]);
        G[n] = static_cast<std::uint16_t>(r);
        C[n] = col;
        N[n] = sn[i];
        ++n;
      }
    }
  }

#ifdef OGM_LIDAR_AVX512
  /// traceBlock for the default options (no noise, no drop-out), one packet per AVX-512
  /// register: stages per ray the range, intensity, label and instance, and per column a
  /// bit mask of the returns (see emit512).
  OGM_AVX512 void traceBlock512(int c0, int c1, Stage& S) {
    const auto& cfg = sensor.config();
    const int beams = sensor.beams();
    const float max_r = static_cast<float>(cfg.max_range_m);
    const bool inten = cfg.intensity_model;
    const std::size_t st = static_cast<std::size_t>(stride16), chunks = st / 16;
    S.resize(static_cast<std::size_t>(kBlockCols) * st, static_cast<std::size_t>(kBlockCols) * chunks);
    const int* slabel = reinterpret_cast<const int*>(static_label32.data());
    const int* ilabel = reinterpret_cast<const int*>(inst_label32.data());
    const int* iinst = reinterpret_cast<const int*>(inst_instance.data());
    RTCScene scene = W().top.get();
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    const __m512 vmin = _mm512_set1_ps(static_cast<float>(cfg.min_range_m));
    const __m512 one = _mm512_set1_ps(1.0f), tiny = _mm512_set1_ps(1e-30f), zero = _mm512_setzero_ps();
    const __m512i invalid = _mm512_set1_epi32(static_cast<int>(RTC_INVALID_GEOMETRY_ID));
    const __m512i izero = _mm512_setzero_si512();
    const __m512 absmask = _mm512_castsi512_ps(_mm512_set1_epi32(0x7FFFFFFF));
    static_assert(core::kNumFineClasses <= 32, "reflectivity table of two AVX-512 registers");
    alignas(64) float rtab[32] = {};
    std::copy(refl.begin(), refl.end(), rtab);
    const __m512 refl_lo = _mm512_load_ps(rtab), refl_hi = _mm512_load_ps(rtab + 16);
    std::size_t count = 0;
    for (int cb = c0; cb < c1; cb += kPacketCols) {
      const std::size_t col0 = static_cast<std::size_t>(cb - c0);
      float* T = S.range.data() + col0 * st;
      float* I = S.intensity.data() + col0 * st;
      std::uint32_t* L = S.label32.data() + col0 * st;
      std::uint32_t* N = S.instance.data() + col0 * st;
      std::uint16_t* K = S.keep16.data() + col0 * chunks;
      for (int rb = 0; rb < beams; rb += kPacketRings) {
        fillPacket(cb, c1, rb, max_r, rh, valid);
        rtcIntersect16(valid, scene, &ctx, &rh);
        const __m512 t = _mm512_load_ps(rh.ray.tfar);
        const __mmask16 keep = _mm512_cmpneq_epi32_mask(_mm512_load_si512(valid), izero) &
                               _mm512_cmpneq_epi32_mask(_mm512_load_si512(rh.hit.geomID), invalid) &
                               _mm512_cmp_ps_mask(t, vmin, _CMP_NLT_UQ);
        // Labels: the static world's per-triangle label, or the instance's label and id.
        const __m512i inst = _mm512_maskz_mov_epi32(keep, _mm512_load_si512(rh.hit.instID[0]));
        const __mmask16 stat = _mm512_cmpeq_epi32_mask(inst, izero);
        const __m512i prim = _mm512_maskz_mov_epi32(keep & stat, _mm512_load_si512(rh.hit.primID));
        __m512i lab = _mm512_mask_i32gather_epi32(izero, 0xFFFF, prim, slabel, 4), ins = izero;
        if (stat != 0xFFFF) {  // some lane hit an agent
          lab = _mm512_mask_blend_epi32(stat, _mm512_mask_i32gather_epi32(izero, 0xFFFF, inst, ilabel, 4), lab);
          ins = _mm512_mask_i32gather_epi32(izero, 0xFFFF, inst, iinst, 4);
        }
        __m512 iv = zero;
        if (inten) {
          const __m512 nx = _mm512_load_ps(rh.hit.Ng_x), ny = _mm512_load_ps(rh.hit.Ng_y),
                       nz = _mm512_load_ps(rh.hit.Ng_z);
          const __m512 nn2 =
              _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(nx, nx), _mm512_mul_ps(ny, ny)), _mm512_mul_ps(nz, nz));
          const __m512 dot =
              _mm512_and_ps(absmask, _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(nx, _mm512_load_ps(rh.ray.dir_x)),
                                                                 _mm512_mul_ps(ny, _mm512_load_ps(rh.ray.dir_y))),
                                                   _mm512_mul_ps(nz, _mm512_load_ps(rh.ray.dir_z))));
          // std::max(nn2, tiny) = nn2 < tiny ? tiny : nn2
          const __m512 den = _mm512_sqrt_ps(_mm512_mask_blend_ps(_mm512_cmp_ps_mask(nn2, tiny, _CMP_LT_OQ), nn2, tiny));
          const __m512 cosi =
              _mm512_mask_blend_ps(_mm512_cmp_ps_mask(nn2, zero, _CMP_GT_OQ), one, _mm512_div_ps(dot, den));
          // std::min(1.0f, r * cosi) = (r * cosi < 1) ? r * cosi : 1
          // reflectivity[label]: a two-register table look-up (at most 32 classes)
          const __m512 ri = _mm512_mul_ps(_mm512_permutex2var_ps(refl_lo, lab, refl_hi), cosi);
          iv = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(ri, one, _CMP_LT_OQ), one, ri);
        }
        count += static_cast<std::size_t>(__builtin_popcount(keep));
        // Lanes 4 gc .. 4 gc + 3 are rings rb .. rb + 3 of column cb + gc.
        const std::size_t r = static_cast<std::size_t>(rb);
        const unsigned bit = static_cast<unsigned>(rb & 15);
        const std::size_t chunk = r / 16;
        _mm_storeu_ps(T + r, _mm512_extractf32x4_ps(t, 0));
        _mm_storeu_ps(T + st + r, _mm512_extractf32x4_ps(t, 1));
        _mm_storeu_ps(T + 2 * st + r, _mm512_extractf32x4_ps(t, 2));
        _mm_storeu_ps(T + 3 * st + r, _mm512_extractf32x4_ps(t, 3));
        _mm_storeu_ps(I + r, _mm512_extractf32x4_ps(iv, 0));
        _mm_storeu_ps(I + st + r, _mm512_extractf32x4_ps(iv, 1));
        _mm_storeu_ps(I + 2 * st + r, _mm512_extractf32x4_ps(iv, 2));
        _mm_storeu_ps(I + 3 * st + r, _mm512_extractf32x4_ps(iv, 3));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(L + r), _mm512_extracti32x4_epi32(lab, 0));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(L + st + r), _mm512_extracti32x4_epi32(lab, 1));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(L + 2 * st + r), _mm512_extracti32x4_epi32(lab, 2));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(L + 3 * st + r), _mm512_extracti32x4_epi32(lab, 3));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(N + r), _mm512_extracti32x4_epi32(ins, 0));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(N + st + r), _mm512_extracti32x4_epi32(ins, 1));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(N + 2 * st + r), _mm512_extracti32x4_epi32(ins, 2));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(N + 3 * st + r), _mm512_extracti32x4_epi32(ins, 3));
        const unsigned m = keep;
        K[chunk] = static_cast<std::uint16_t>(K[chunk] | ((m & 0xFu) << bit));
        K[chunks + chunk] = static_cast<std::uint16_t>(K[chunks + chunk] | (((m >> 4) & 0xFu) << bit));
        K[2 * chunks + chunk] = static_cast<std::uint16_t>(K[2 * chunks + chunk] | (((m >> 8) & 0xFu) << bit));
        K[3 * chunks + chunk] = static_cast<std::uint16_t>(K[3 * chunks + chunk] | (((m >> 12) & 0xFu) << bit));
      }
    }
    S.count = count;
  }

  /// emit for traceBlock512's stages: per column and 16 rings, the ego-frame points from
  /// the staged ranges (the same arithmetic as traceBlock), then every field's returns
  /// compressed into the cloud with masked stores (nothing written past a return).
  OGM_AVX512 void emit512(const Stage& S, int c0, int c1, std::size_t o, core::LabeledCloud& cloud) const {
    const std::size_t st = static_cast<std::size_t>(stride16), chunks = st / 16;
    const auto& ca = sensor.cosAzimuth();
    const auto& sa = sensor.sinAzimuth();
    const __m512i iota = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    // The cloud's arrays in locals: the masked stores could alias the vectors' members.
    const auto [X, Y, Z, I, R, T, L, G, C, N, sr, si, sl, sn, sk] = emitPointers(cloud, o, S);
    std::size_t n = 0;
    for (int c = c0; c < c1; ++c) {
      const ColumnState& s = columns[static_cast<std::size_t>(c)];
      const std::size_t j = static_cast<std::size_t>(c - c0);
      const __m512 cac = _mm512_set1_ps(ca[static_cast<std::size_t>(c)]),
                   sac = _mm512_set1_ps(sa[static_cast<std::size_t>(c)]);
      const __m512 a0 = _mm512_set1_ps(s.A[0]), a1 = _mm512_set1_ps(s.A[1]), a2 = _mm512_set1_ps(s.A[2]);
      const __m512 a3 = _mm512_set1_ps(s.A[3]), a4 = _mm512_set1_ps(s.A[4]), a5 = _mm512_set1_ps(s.A[5]);
      const __m512 a6 = _mm512_set1_ps(s.A[6]), a7 = _mm512_set1_ps(s.A[7]), a8 = _mm512_set1_ps(s.A[8]);
      const __m512 b0 = _mm512_set1_ps(s.b[0]), b1 = _mm512_set1_ps(s.b[1]), b2 = _mm512_set1_ps(s.b[2]);
      const __m512 dt = _mm512_set1_ps(s.dt);
      const __m256i col = _mm256_set1_epi16(static_cast<short>(c));
      for (std::size_t q = 0; q < chunks; ++q) {
        const __mmask16 m = sk[j * chunks + q];
        if (m == 0) continue;
        const std::size_t i = j * st + 16 * q;
        const __m512 t = _mm512_loadu_ps(sr + i);
        const __m512 tc = _mm512_mul_ps(t, _mm512_loadu_ps(ce16.data() + 16 * q));
        const __m512 vx = _mm512_mul_ps(tc, cac), vy = _mm512_mul_ps(tc, sac),
                     vz = _mm512_mul_ps(t, _mm512_loadu_ps(se16.data() + 16 * q));
        const __m512 x = _mm512_add_ps(
            _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(a0, vx), _mm512_mul_ps(a1, vy)), _mm512_mul_ps(a2, vz)), b0);
        const __m512 y = _mm512_add_ps(
            _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(a3, vx), _mm512_mul_ps(a4, vy)), _mm512_mul_ps(a5, vz)), b1);
        const __m512 z = _mm512_add_ps(
            _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(a6, vx), _mm512_mul_ps(a7, vy)), _mm512_mul_ps(a8, vz)), b2);
        const unsigned k = static_cast<unsigned>(__builtin_popcount(m));
        const __mmask16 w = static_cast<__mmask16>((1u << k) - 1u);
        _mm512_mask_storeu_ps(X + n, w, _mm512_maskz_compress_ps(m, x));
        _mm512_mask_storeu_ps(Y + n, w, _mm512_maskz_compress_ps(m, y));
        _mm512_mask_storeu_ps(Z + n, w, _mm512_maskz_compress_ps(m, z));
        _mm512_mask_storeu_ps(I + n, w, _mm512_maskz_compress_ps(m, _mm512_loadu_ps(si + i)));
        _mm512_mask_storeu_ps(R + n, w, _mm512_maskz_compress_ps(m, t));
        _mm512_mask_storeu_ps(T + n, w, dt);
        const __m512i lab = _mm512_loadu_si512(sl + i);
        _mm256_mask_storeu_epi16(L + n, w, _mm512_maskz_cvtepi32_epi16(0xFFFF, _mm512_maskz_compress_epi32(m, lab)));
        const __m512i ring = _mm512_add_epi32(iota, _mm512_set1_epi32(static_cast<int>(16 * q)));
        _mm256_mask_storeu_epi16(G + n, w, _mm512_maskz_cvtepi32_epi16(0xFFFF, _mm512_maskz_compress_epi32(m, ring)));
        _mm256_mask_storeu_epi16(C + n, w, col);
        _mm512_mask_storeu_epi32(N + n, w, _mm512_maskz_compress_epi32(m, _mm512_loadu_si512(sn + i)));
        n += k;
      }
    }
  }
#endif

  /// One worker of a sweep: takes blocks in ticket order, traces each into a stage, and
  /// writes a staged block into the cloud as soon as the blocks before it are counted (so
  /// its offset is known). It waits only at the end, for the blocks of the other workers
  /// that come before its own.
  void work(int nb, std::uint64_t frame_key, core::LabeledCloud& cloud) {
    const int ncols = sensor.columns();
    auto& pool = stages();
    std::vector<Stage*> spare, pending;  // pending: oldest first
    for (auto& st : pool) spare.push_back(&st);
    std::size_t head = 0;
    auto flush = [&] {
      while (head < pending.size() && order.frontier.load(std::memory_order_acquire) > pending[head]->block) {
        Stage& S = *pending[head++];
        const int c0 = S.block * kBlockCols, c1 = std::min(ncols, (S.block + 1) * kBlockCols);
        const std::size_t o = order.off[static_cast<std::size_t>(S.block)];
#ifdef OGM_LIDAR_AVX512
        if (avx512) {
          emit512(S, c0, c1, o, cloud);
        } else {
          emit(S, c0, c1, o, cloud);
        }
#else
        emit(S, c0, c1, o, cloud);
#endif
        spare.push_back(&S);
      }
    };
    for (;;) {
      flush();
      const int b = order.ticket.fetch_add(1);
      if (b >= nb) break;
      if (spare.empty()) spare.push_back(&pool.emplace_back());
      Stage& S = *spare.back();
      spare.pop_back();
      S.block = b;
      const int c0 = b * kBlockCols, c1 = std::min(ncols, (b + 1) * kBlockCols);
#ifdef OGM_LIDAR_AVX512
      if (avx512) {
        traceBlock512(c0, c1, S);
      } else {
        traceBlock(c0, c1, frame_key, S);
      }
#else
      traceBlock(c0, c1, frame_key, S);
#endif
      pending.push_back(&S);
      order.publish(b, S.count);
    }
    // The wait at the end is short (the other workers' last blocks): spin, then yield.
    for (int spins = 0; head < pending.size(); ++spins) {
      flush();
      if (head == pending.size()) break;
#if defined(__x86_64__) || defined(__i386__)
      if (spins < 4096) {
        _mm_pause();
        continue;
      }
#endif
      std::this_thread::yield();
    }
  }

  void sweep(const core::WorldState& prev, const core::WorldState& cur, core::LabeledCloud& cloud) {
    const double t0 = nowMs();
    prepare(prev, cur);
    // Flat label / instance tables by top-scene instance id (entry 0: the static world).
    inst_label32.assign(1, 0);
    inst_instance.assign(1, 0);
    inst_label32.insert(inst_label32.end(), W().agent_label.begin(), W().agent_label.end());
    inst_instance.insert(inst_instance.end(), W().agent_instance.begin(), W().agent_instance.end());
    const double t1 = nowMs();
    const std::uint64_t frame_key =
        hashKeys(seed, static_cast<std::uint64_t>(static_cast<std::int64_t>(cur.step)), 0x11DA5);
    const int nb = nblocks;
    cloud.timestamp = cur.time;
    // Room for every ray; shrunk to the returns at the end (reused buffers keep their
    // contents: only growth is zero-filled).
    const std::size_t rays = static_cast<std::size_t>(sensor.rays());
    for (auto* v : {&cloud.x, &cloud.y, &cloud.z, &cloud.intensity, &cloud.range, &cloud.time_offset}) v->resize(rays);
    cloud.label.resize(rays);
    cloud.ring.resize(rays);
    cloud.column.resize(rays);
    cloud.instance.resize(rays);
    order.reset(nb);
    W().run([&] {
      const int workers = std::max(1, tbb::this_task_arena::max_concurrency());
      tbb::parallel_for(
          tbb::blocked_range<int>(0, workers, 1),
          [&](const tbb::blocked_range<int>& rg) {
            for (int w = rg.begin(); w < rg.end(); ++w) work(nb, frame_key, cloud);
          },
          tbb::simple_partitioner());
    });
    const std::size_t total = order.off[static_cast<std::size_t>(nb)];
    for (auto* v : {&cloud.x, &cloud.y, &cloud.z, &cloud.intensity, &cloud.range, &cloud.time_offset}) v->resize(total);
    cloud.label.resize(total);
    cloud.ring.resize(total);
    cloud.column.resize(total);
    cloud.instance.resize(total);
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
    const int nb = nblocks;
    const float max_r = static_cast<float>(sensor.config().max_range_m);
    RTCScene scene = W().top.get();
    std::vector<std::size_t> hits(static_cast<std::size_t>(nb), 0);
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
