#include "eval/frame_renders.hpp"

#include <cstdio>

#include "io/atomic.hpp"

namespace ogm::eval {

std::vector<std::filesystem::path> writeFrameRenders(Renderer& r, const core::Frame& frame,
                                                     const core::LabeledCloud* cloud, const std::filesystem::path& dir,
                                                     int index, const FrameRenderOptions& o) {
  io::ensureWritableDir(dir);
  char num[16];
  std::snprintf(num, sizeof num, "%06d", index);
  std::vector<std::filesystem::path> files = {dir / ("eogm_" + std::string(num) + ".png"),
                                              dir / ("smgm_" + std::string(num) + ".png")};
  writePng(r.eogm(frame.eogm, o.cell_px), files[0]);
  writePng(r.smgm(frame.smgm, o.cell_px), files[1]);
  if (o.scene_width > 0 && o.scene_height > 0) {
    SceneView v;
    v.cloud = cloud;
    v.agents = &frame.agents;
    v.eogm = &frame.eogm;
    files.push_back(dir / ("scene_" + std::string(num) + ".png"));
    writePng(r.scene(v, o.scene_width, o.scene_height, o.camera), files.back());
  }
  return files;
}

}  // namespace ogm::eval
