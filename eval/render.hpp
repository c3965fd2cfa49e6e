#pragma once
// Headless renders through OSMesa (Mesa's software GL): eOGMs and SMGMs as
// nearest-filtered textures, and a 3-D chase-camera view of one frame. No GL type in
// this header; GL lives in eval/render.cpp only.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/frame.hpp"
#include "core/grids.hpp"
#include "core/labeled_cloud.hpp"
#include "eval/image.hpp"

namespace ogm::eval {

/// eOGM colour of one cell, the paper's: RGB = (m(O), 1 - m(O) - m(E), m(E)) x 255,
/// i.e. occupied red, unknown green, empty blue.
Rgb eogmColour(float m_occ, float m_free);

/// SMGM palette (docs/EVALUATION.md), after SemanticKITTI's colours, indexed by SMGM id:
/// 0 unobserved black, 1 car light blue, 2 other vehicle purple, 3 bicyclist magenta,
/// 4 pedestrian red, 5 traffic object pale yellow, 6 building orange, 7 vegetation
/// green, 8 road violet, 9 undrivable surface dark purple, 10 ego white, 11 others grey.
const std::array<Rgb, core::kNumSmgmClasses>& smgmPalette();

/// Chase camera for the 3-D view, in the ego frame (x forward, y left, z up).
struct ChaseCamera {
  double back = 16.0;                  ///< eye behind the ego [m]
  double height = 11.0;                ///< eye above the ground [m]
  double look_ahead = 8.0;             ///< target point ahead of the ego, on the ground [m]
  double fov_y_deg = 60.0;             ///< vertical field of view [deg]
  double near_m = 0.5, far_m = 200.0;  ///< clip planes [m]
};

/// One frame in the ego frame, as the 3-D view draws it. Pointers are borrowed; null
/// parts are not drawn.
struct SceneView {
  const core::LabeledCloud* cloud = nullptr;                   ///< points coloured by SMGM class
  const std::vector<core::AgentRecord>* agents = nullptr;      ///< boxes coloured by class
  const core::EvidentialGrid* eogm = nullptr;                  ///< drawn on the ground (z = 0)
  double ego_length = 4.5, ego_width = 1.8, ego_height = 1.5;  ///< ego box [m]
  float point_size = 2.0f;                                     ///< [px]
};

/// An OSMesa context (RAII) and the renders. Every GL entry point is fetched through
/// OSMesaGetProcAddress (DESIGN.md: libsumocpp drags GLVND's libGL into the link, where
/// plain gl* calls draw nothing), and libOSMesa itself is opened at run time, so a
/// machine without it still runs everything else. Not thread-safe: one Renderer per
/// thread. Deterministic for a given machine and Mesa version.
class Renderer {
 public:
  /// Throws core::Error "OSMesa unavailable: ..." when libOSMesa cannot be loaded (or
  /// $OGM_OSMESA_LIBRARY, which overrides the library file) or no context can be made.
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// GL_VERSION of the context, e.g. "4.5 (Compatibility Profile) Mesa 22.3.6".
  std::string glVersion();

  /// eOGM planes m(O), m(E) (rows x cols, row-major) as an image of cell_px pixels per
  /// cell, row 0 at the top. Throws core::Error for bad sizes.
  Image eogm(const float* m_occ, const float* m_free, int rows, int cols, int cell_px);
  Image eogm(const core::EvidentialGrid& g, int cell_px) {
    return eogm(g.occ.data(), g.free.data(), g.spec.rows, g.spec.cols, cell_px);
  }
  /// SMGM ids (rows x cols) in smgmPalette(); ids above 11 draw as "others".
  Image smgm(const std::uint8_t* ids, int rows, int cols, int cell_px);
  Image smgm(const core::SemanticGrid& g, int cell_px) { return smgm(g.ids.data(), g.spec.rows, g.spec.cols, cell_px); }
  /// 3-D chase-camera view, width x height pixels.
  Image scene(const SceneView& view, int width, int height, const ChaseCamera& cam = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ogm::eval
