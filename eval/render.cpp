// OSMesa renders. GL is reached only through function pointers from
// OSMesaGetProcAddress, and libOSMesa is dlopen'ed (see render.hpp).
#include "eval/render.hpp"

#include <GL/gl.h>
#include <GL/osmesa.h>
#include <dlfcn.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <utility>

#include "core/error.hpp"

namespace ogm::eval {

Rgb eogmColour(float m_occ, float m_free) {
  auto q = [](float v) { return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.f, 1.f) * 255.f)); };
  return {q(m_occ), q(1.f - m_occ - m_free), q(m_free)};
}

const std::array<Rgb, core::kNumSmgmClasses>& smgmPalette() {
  static const std::array<Rgb, core::kNumSmgmClasses> p = {{
      {0, 0, 0},        // 0 unobserved
      {100, 150, 245},  // 1 car
      {80, 30, 180},    // 2 other vehicle
      {255, 40, 200},   // 3 bicyclist
      {255, 30, 30},    // 4 pedestrian
      {255, 240, 150},  // 5 traffic object
      {255, 200, 0},    // 6 building
      {0, 175, 0},      // 7 vegetation
      {255, 0, 255},    // 8 road
      {75, 0, 75},      // 9 undrivable surface
      {255, 255, 255},  // 10 ego vehicle
      {150, 150, 150},  // 11 others
  }};
  return p;
}

namespace {

// libOSMesa, opened once per process and kept for its lifetime (unloading Mesa is unsafe).
struct OsMesaLib {
  decltype(&::OSMesaCreateContextExt) createContextExt = nullptr;
  decltype(&::OSMesaDestroyContext) destroyContext = nullptr;
  decltype(&::OSMesaMakeCurrent) makeCurrent = nullptr;
  decltype(&::OSMesaGetProcAddress) getProcAddress = nullptr;
  std::string error;  // why it is unavailable; empty when loaded
};

const OsMesaLib& osmesa() {
  static const OsMesaLib lib = [] {
    OsMesaLib l;
    std::vector<std::string> names;
    if (const char* env = std::getenv("OGM_OSMESA_LIBRARY"); env && *env)
      names.emplace_back(env);
    else
      names = {"libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"};
    void* h = nullptr;
    std::string errs;
    for (const auto& n : names) {
      h = dlopen(n.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (h) break;
      const char* e = dlerror();
      errs += (errs.empty() ? "" : "; ") + std::string(e ? e : n);
    }
    if (!h) {
      l.error = "cannot load libOSMesa (" + errs + "); install the Debian package 'libosmesa6'";
      return l;
    }
    l.createContextExt = reinterpret_cast<decltype(l.createContextExt)>(dlsym(h, "OSMesaCreateContextExt"));
    l.destroyContext = reinterpret_cast<decltype(l.destroyContext)>(dlsym(h, "OSMesaDestroyContext"));
    l.makeCurrent = reinterpret_cast<decltype(l.makeCurrent)>(dlsym(h, "OSMesaMakeCurrent"));
    l.getProcAddress = reinterpret_cast<decltype(l.getProcAddress)>(dlsym(h, "OSMesaGetProcAddress"));
    if (!l.createContextExt || !l.destroyContext || !l.makeCurrent || !l.getProcAddress)
      l.error = "the loaded libOSMesa lacks the OSMesa entry points";
    return l;
  }();
  return lib;
}

// The GL entry points the renders use (compatibility profile, fixed function).
struct Gl {
#define OGM_GL_FN(name) decltype(&::name) name = nullptr;
// clang-format off
#define OGM_GL_FUNCTIONS(X) \
  X(glViewport)             \
  X(glClearColor)           \
  X(glClear)                \
  X(glEnable)               \
  X(glDisable)              \
  X(glGenTextures)          \
  X(glDeleteTextures)       \
  X(glBindTexture)          \
  X(glTexParameteri)        \
  X(glTexImage2D)           \
  X(glPixelStorei)          \
  X(glTexEnvi)              \
  X(glBegin)                \
  X(glEnd)                  \
  X(glVertex3f)             \
  X(glTexCoord2f)           \
  X(glColor3ub)             \
  X(glColor4ub)             \
  X(glMatrixMode)           \
  X(glLoadIdentity)         \
  X(glLoadMatrixd)          \
  X(glOrtho)                \
  X(glPointSize)            \
  X(glLineWidth)            \
  X(glFinish)               \
  X(glDepthFunc)            \
  X(glEnableClientState)    \
  X(glDisableClientState)   \
  X(glVertexPointer)        \
  X(glColorPointer)         \
  X(glDrawArrays)           \
  X(glGetString)            \
  X(glPolygonOffset)        \
  X(glDepthMask)            \
  X(glHint)
  // clang-format on
  OGM_GL_FUNCTIONS(OGM_GL_FN)
#undef OGM_GL_FN
};

/// One texture name of the current GL context, deleted when it goes (also when a render
/// throws between creating and using it).
class Texture {
 public:
  Texture() = default;
  Texture(const Gl& gl, GLuint id) : gl_(&gl), id_(id) {}
  Texture(Texture&& o) noexcept : gl_(o.gl_), id_(std::exchange(o.id_, 0)) {}
  Texture& operator=(Texture&& o) noexcept {
    if (this != &o) {
      reset();
      gl_ = o.gl_;
      id_ = std::exchange(o.id_, 0);
    }
    return *this;
  }
  Texture(const Texture&) = delete;
  Texture& operator=(const Texture&) = delete;
  ~Texture() { reset(); }

 private:
  void reset() {
    if (id_) gl_->glDeleteTextures(1, &id_);
    id_ = 0;
  }
  const Gl* gl_ = nullptr;
  GLuint id_ = 0;
};

struct ContextDeleter {
  void operator()(osmesa_context* c) const {
    if (c) osmesa().destroyContext(c);
  }
};

// Default box heights by agent class (the dataset's agents carry no height) [m].
double agentHeight(core::AgentClass c) {
  switch (c) {
    case core::AgentClass::kCar:
      return 1.5;
    case core::AgentClass::kOtherVehicle:
      return 3.0;
    case core::AgentClass::kBicyclist:
      return 1.7;
    case core::AgentClass::kPedestrian:
      return 1.8;
  }
  return 1.5;
}
std::uint8_t agentSmgm(core::AgentClass c) {
  switch (c) {
    case core::AgentClass::kCar:
      return 1;
    case core::AgentClass::kOtherVehicle:
      return 2;
    case core::AgentClass::kBicyclist:
      return 3;
    case core::AgentClass::kPedestrian:
      return 4;
  }
  return 11;
}

}  // namespace

struct Renderer::Impl {
  std::unique_ptr<osmesa_context, ContextDeleter> ctx;
  Gl gl;
  std::vector<std::uint8_t> buffer;  // OSMesa colour buffer, bottom-up RGBA
  int w = 0, h = 0;

  void bind(int width, int height) {
    if (width < 1 || height < 1 || width > 16384 || height > 16384)
      throw core::Error("Renderer: image size " + std::to_string(width) + "x" + std::to_string(height) +
                        " outside [1, 16384]");
    buffer.assign(static_cast<std::size_t>(width) * height * 4, 0);
    if (!osmesa().makeCurrent(ctx.get(), buffer.data(), GL_UNSIGNED_BYTE, width, height))
      throw core::Error("Renderer: OSMesaMakeCurrent failed for " + std::to_string(width) + "x" +
                        std::to_string(height));
    w = width;
    h = height;
    gl.glViewport(0, 0, width, height);
  }

  // Flip the bottom-up buffer into a top-down Image.
  Image read() {
    gl.glFinish();
    Image img(w, h);
    const std::size_t row = static_cast<std::size_t>(w) * 4;
    for (int y = 0; y < h; ++y)
      std::copy_n(buffer.data() + static_cast<std::size_t>(h - 1 - y) * row, row, img.rgba.data() + y * row);
    for (std::size_t i = 3; i < img.rgba.size(); i += 4) img.rgba[i] = 255;
    return img;
  }

  // RGBA texture with nearest filtering, bound.
  Texture texture(const std::vector<std::uint8_t>& rgba, int cols, int rows) {
    GLuint id = 0;
    gl.glGenTextures(1, &id);
    Texture t(gl, id);
    gl.glBindTexture(GL_TEXTURE_2D, id);
    gl.glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl.glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, cols, rows, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    gl.glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE);
    return t;
  }

  // A rows x cols RGBA texture drawn over the whole viewport, row 0 at the top.
  Image flat(const std::vector<std::uint8_t>& rgba, int rows, int cols, int cell_px) {
    if (rows < 1 || cols < 1 || cell_px < 1)
      throw core::Error("Renderer: grid " + std::to_string(rows) + "x" + std::to_string(cols) + " at " +
                        std::to_string(cell_px) + " px/cell is empty");
    bind(cols * cell_px, rows * cell_px);
    gl.glDisable(GL_DEPTH_TEST);
    gl.glClearColor(0, 0, 0, 1);
    gl.glClear(GL_COLOR_BUFFER_BIT);
    gl.glMatrixMode(GL_PROJECTION);
    gl.glLoadIdentity();
    gl.glOrtho(0, w, 0, h, -1, 1);
    gl.glMatrixMode(GL_MODELVIEW);
    gl.glLoadIdentity();
    const Texture t = texture(rgba, cols, rows);
    gl.glEnable(GL_TEXTURE_2D);
    gl.glBegin(GL_QUADS);
    gl.glTexCoord2f(0, 1);
    gl.glVertex3f(0, 0, 0);
    gl.glTexCoord2f(1, 1);
    gl.glVertex3f(static_cast<float>(w), 0, 0);
    gl.glTexCoord2f(1, 0);
    gl.glVertex3f(static_cast<float>(w), static_cast<float>(h), 0);
    gl.glTexCoord2f(0, 0);
    gl.glVertex3f(0, static_cast<float>(h), 0);
    gl.glEnd();
    gl.glDisable(GL_TEXTURE_2D);
    return read();
  }

  void box(double cx, double cy, double yaw, double len, double wid, double hgt, Rgb col) {
    const double c = std::cos(yaw), s = std::sin(yaw);
    float v[8][3];
    for (int i = 0; i < 8; ++i) {
      const double lx = (i & 1 ? 0.5 : -0.5) * len, ly = (i & 2 ? 0.5 : -0.5) * wid;
      v[i][0] = static_cast<float>(cx + c * lx - s * ly);
      v[i][1] = static_cast<float>(cy + s * lx + c * ly);
      v[i][2] = static_cast<float>(i & 4 ? hgt : 0.02);
    }
    static const int faces[6][4] = {{4, 5, 7, 6}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}, {0, 1, 3, 2}};
    gl.glBegin(GL_QUADS);
    for (int f = 0; f < 6; ++f) {
      const double shade = f == 0 ? 1.0 : (f == 5 ? 0.4 : (f < 3 ? 0.75 : 0.6));  // top bright, sides darker
      gl.glColor3ub(static_cast<GLubyte>(col[0] * shade), static_cast<GLubyte>(col[1] * shade),
                    static_cast<GLubyte>(col[2] * shade));
      for (int k = 0; k < 4; ++k) gl.glVertex3f(v[faces[f][k]][0], v[faces[f][k]][1], v[faces[f][k]][2]);
    }
    gl.glEnd();
    static const int edges[12][2] = {{0, 1}, {1, 3}, {3, 2}, {2, 0}, {4, 5}, {5, 7},
                                     {7, 6}, {6, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
    gl.glColor3ub(20, 20, 20);
    gl.glBegin(GL_LINES);
    for (const auto& e : edges) {
      gl.glVertex3f(v[e[0]][0], v[e[0]][1], v[e[0]][2] + 0.01f);
      gl.glVertex3f(v[e[1]][0], v[e[1]][1], v[e[1]][2] + 0.01f);
    }
    gl.glEnd();
  }
};

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {
  const OsMesaLib& lib = osmesa();
  if (!lib.error.empty()) throw core::Error("OSMesa unavailable: " + lib.error);
  impl_->ctx.reset(lib.createContextExt(OSMESA_RGBA, 24, 0, 0, nullptr));
  if (!impl_->ctx) throw core::Error("OSMesa unavailable: OSMesaCreateContextExt failed");
  std::vector<std::uint8_t> one(4);
  if (!lib.makeCurrent(impl_->ctx.get(), one.data(), GL_UNSIGNED_BYTE, 1, 1))
    throw core::Error("OSMesa unavailable: OSMesaMakeCurrent failed");
  Gl& gl = impl_->gl;
  std::string missing;
#define OGM_GL_LOAD(name)                                                   \
  gl.name = reinterpret_cast<decltype(gl.name)>(lib.getProcAddress(#name)); \
  if (!gl.name) missing += std::string(missing.empty() ? "" : ", ") + #name;
  OGM_GL_FUNCTIONS(OGM_GL_LOAD)
#undef OGM_GL_LOAD
  if (!missing.empty()) throw core::Error("OSMesa unavailable: no GL entry point for " + missing);
}

Renderer::~Renderer() = default;

std::string Renderer::glVersion() {
  impl_->bind(1, 1);
  const GLubyte* v = impl_->gl.glGetString(GL_VERSION);
  return v ? reinterpret_cast<const char*>(v) : "unknown";
}

Image Renderer::eogm(const float* m_occ, const float* m_free, int rows, int cols, int cell_px) {
  if (!m_occ || !m_free) throw core::Error("Renderer::eogm: null grid");
  const std::size_t n = static_cast<std::size_t>(std::max(rows, 0)) * std::max(cols, 0);
  std::vector<std::uint8_t> rgba(n * 4);
  for (std::size_t i = 0; i < n; ++i) {
    const Rgb c = eogmColour(m_occ[i], m_free[i]);
    rgba[4 * i] = c[0];
    rgba[4 * i + 1] = c[1];
    rgba[4 * i + 2] = c[2];
    rgba[4 * i + 3] = 255;
  }
  return impl_->flat(rgba, rows, cols, cell_px);
}

Image Renderer::smgm(const std::uint8_t* ids, int rows, int cols, int cell_px) {
  if (!ids) throw core::Error("Renderer::smgm: null grid");
  const std::size_t n = static_cast<std::size_t>(std::max(rows, 0)) * std::max(cols, 0);
  std::vector<std::uint8_t> rgba(n * 4);
  const auto& pal = smgmPalette();
  for (std::size_t i = 0; i < n; ++i) {
    const Rgb& c = pal[std::min<std::size_t>(ids[i], core::kNumSmgmClasses - 1)];
    rgba[4 * i] = c[0];
    rgba[4 * i + 1] = c[1];
    rgba[4 * i + 2] = c[2];
    rgba[4 * i + 3] = 255;
  }
  return impl_->flat(rgba, rows, cols, cell_px);
}

Image Renderer::scene(const SceneView& view, int width, int height, const ChaseCamera& cam) {
  Impl& im = *impl_;
  Gl& gl = im.gl;
  im.bind(width, height);
  gl.glClearColor(0.12f, 0.12f, 0.14f, 1.f);
  gl.glEnable(GL_DEPTH_TEST);
  gl.glDepthFunc(GL_LEQUAL);
  gl.glDepthMask(GL_TRUE);
  gl.glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

  // Projection (perspective) and view (look-at), column-major as GL expects.
  const double aspect = static_cast<double>(width) / height;
  const double f = 1.0 / std::tan(0.5 * cam.fov_y_deg * core::kPi / 180.0);
  const double n = cam.near_m, fa = cam.far_m;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = f / aspect;
  P(1, 1) = f;
  P(2, 2) = (fa + n) / (n - fa);
  P(2, 3) = 2 * fa * n / (n - fa);
  P(3, 2) = -1;
  const Eigen::Vector3d eye(-cam.back, 0, cam.height), target(cam.look_ahead, 0, 0), up(0, 0, 1);
  const Eigen::Vector3d fw = (target - eye).normalized(), side = fw.cross(up).normalized(), u = side.cross(fw);
  Eigen::Matrix4d V = Eigen::Matrix4d::Identity();
  V.block<1, 3>(0, 0) = side.transpose();
  V.block<1, 3>(1, 0) = u.transpose();
  V.block<1, 3>(2, 0) = -fw.transpose();
  V(0, 3) = -side.dot(eye);
  V(1, 3) = -u.dot(eye);
  V(2, 3) = fw.dot(eye);
  gl.glMatrixMode(GL_PROJECTION);
  gl.glLoadMatrixd(P.data());
  gl.glMatrixMode(GL_MODELVIEW);
  gl.glLoadMatrixd(V.data());

  // The eOGM on the ground, pushed back in depth so ground points and boxes win.
  Texture tex;
  if (view.eogm) {
    const auto& g = *view.eogm;
    const std::size_t cells = g.spec.cellCount();
    if (g.occ.size() != cells || g.free.size() != cells)
      throw core::Error("Renderer::scene: eOGM arrays do not match " + g.spec.str());
    std::vector<std::uint8_t> rgba(cells * 4);
    for (std::size_t i = 0; i < cells; ++i) {
      const Rgb c = eogmColour(g.occ[i], g.free[i]);
      std::copy(c.begin(), c.end(), rgba.begin() + static_cast<std::ptrdiff_t>(4 * i));
      rgba[4 * i + 3] = 255;
    }
    tex = im.texture(rgba, g.spec.cols, g.spec.rows);
    const float hx = static_cast<float>(0.5 * g.spec.extentX()), hy = static_cast<float>(0.5 * g.spec.extentY());
    gl.glEnable(GL_POLYGON_OFFSET_FILL);
    gl.glPolygonOffset(1.f, 1.f);
    gl.glEnable(GL_TEXTURE_2D);
    gl.glBegin(GL_QUADS);  // row 0 (t = 0) is +y (left of the ego), column 0 (s = 0) is -x
    gl.glTexCoord2f(0, 1);
    gl.glVertex3f(-hx, -hy, 0);
    gl.glTexCoord2f(1, 1);
    gl.glVertex3f(hx, -hy, 0);
    gl.glTexCoord2f(1, 0);
    gl.glVertex3f(hx, hy, 0);
    gl.glTexCoord2f(0, 0);
    gl.glVertex3f(-hx, hy, 0);
    gl.glEnd();
    gl.glDisable(GL_TEXTURE_2D);
    gl.glDisable(GL_POLYGON_OFFSET_FILL);
  }

  // Labeled points, coloured by SMGM class.
  if (view.cloud && !view.cloud->empty()) {
    const auto& c = *view.cloud;
    const auto& pal = smgmPalette();
    std::vector<float> xyz(c.size() * 3);
    std::vector<std::uint8_t> rgba(c.size() * 4);
    for (std::size_t i = 0; i < c.size(); ++i) {
      xyz[3 * i] = c.x[i];
      xyz[3 * i + 1] = c.y[i];
      xyz[3 * i + 2] = c.z[i] + 0.03f;
      const std::uint16_t l = i < c.label.size() ? c.label[i] : 0;
      const auto smgm = l < core::kNumFineClasses
                            ? static_cast<std::size_t>(core::toSmgm(static_cast<core::FineClass>(l)))
                            : static_cast<std::size_t>(core::SmgmClass::kOthers);
      const Rgb& col = pal[smgm];
      rgba[4 * i] = col[0];
      rgba[4 * i + 1] = col[1];
      rgba[4 * i + 2] = col[2];
      rgba[4 * i + 3] = 255;
    }
    gl.glPointSize(view.point_size);
    gl.glEnableClientState(GL_VERTEX_ARRAY);
    gl.glEnableClientState(GL_COLOR_ARRAY);
    gl.glVertexPointer(3, GL_FLOAT, 0, xyz.data());
    gl.glColorPointer(4, GL_UNSIGNED_BYTE, 0, rgba.data());
    gl.glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(c.size()));
    gl.glDisableClientState(GL_COLOR_ARRAY);
    gl.glDisableClientState(GL_VERTEX_ARRAY);
  }

  // Agent boxes and the ego.
  gl.glLineWidth(1.5f);
  if (view.agents)
    for (const auto& a : *view.agents)
      im.box(a.x, a.y, a.yaw, a.length, a.width, agentHeight(a.cls), smgmPalette()[agentSmgm(a.cls)]);
  im.box(0, 0, 0, view.ego_length, view.ego_width, view.ego_height, smgmPalette()[10]);

  return im.read();
}

}  // namespace ogm::eval
