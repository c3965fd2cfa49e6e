#include "eval/render_run.hpp"

#include "core/error.hpp"
#include "eval/image.hpp"
#include "eval/render.hpp"
#include "io/atomic.hpp"
#include "io/dataset.hpp"
#include "io/grids_h5.hpp"
#include "io/kitti.hpp"
#include "io/predictions.hpp"

namespace ogm::eval {

RenderResult renderRun(const RenderOptions& o) {
  if (o.view != "grids" && o.view != "scene")
    throw core::Error("render: --view must be 'grids' or 'scene', got '" + o.view + "'");
  if (o.out.empty()) throw core::Error("render: --out PNG is required");
  {
    auto parent = o.out.parent_path();
    io::ensureWritableDir(parent.empty() ? "." : parent);
  }
  Renderer r;  // fails early, with one line, when OSMesa is missing
  // The grids: a grids file (simulate, grid --kitti) or a dataset (generate).
  std::error_code ec;
  if (!std::filesystem::exists(o.grids, ec)) throw core::Error(o.grids.string() + ": file does not exist");
  core::Frame fr;
  core::GridSpec spec;
  int frames = 0;
  bool dataset = false;
  std::string dataset_error;
  try {
    const io::Split split = io::splitFromName(o.split);
    io::DatasetReader data(o.grids);
    dataset = true;
    spec = data.attributes().grid;
    const std::size_t n = data.size(split);
    if (o.sample >= n)
      throw core::Error(o.grids.string() + ": sample " + std::to_string(o.sample) + " outside split '" + o.split +
                        "' of " + std::to_string(n) + " samples");
    frames = data.attributes().sequence_length;
    if (o.frame < 0 || o.frame >= frames)
      throw core::Error("render: --frame " + std::to_string(o.frame) + " outside [0, " + std::to_string(frames - 1) +
                        "]");
    fr = data.sequence(split, o.sample).frames.at(static_cast<std::size_t>(o.frame));
  } catch (const core::Error& e) {
    if (dataset) throw;
    dataset_error = e.what();
  }
  if (!dataset) {
    io::GridsFile g;
    try {
      g = io::readGrids(o.grids);
    } catch (const core::Error& e) {
      throw core::Error(o.grids.string() + ": neither a grids file (" + e.what() + ") nor a dataset (" + dataset_error +
                        ")");
    }
    spec = g.attributes.grid;
    frames = static_cast<int>(g.frames.size());
    if (o.frame < 0 || o.frame >= frames)
      throw core::Error("render: --frame " + std::to_string(o.frame) + " outside [0, " + std::to_string(frames - 1) +
                        "] of " + o.grids.string());
    fr = std::move(g.frames[static_cast<std::size_t>(o.frame)]);
  }
  const int first = dataset ? 0 : o.start;  // frame the prediction's window starts at

  std::vector<float> pred;
  std::string pred_note;
  if (!o.pred.empty()) {
    io::PredictionReader pr(o.pred);
    const auto& info = pr.info();
    if (info.grid != spec)
      throw core::Error(o.pred.string() + ": predictions on a " + info.grid.str() + " grid, the grids are " +
                        spec.str());
    if (o.sample >= pr.size())
      throw core::Error(o.pred.string() + ": no prediction for sample " + std::to_string(o.sample));
    const int k = o.frame - first - info.observed_frames;
    if (k < 0 || k >= info.predicted_frames)
      throw core::Error("render: --frame " + std::to_string(o.frame) + " is not predicted in " + o.pred.string() +
                        " (frames " + std::to_string(first + info.observed_frames) + ".." +
                        std::to_string(first + info.observed_frames + info.predicted_frames - 1) + ")");
    const auto all = pr.eogm(o.sample);
    const std::size_t cells = spec.cellCount();
    pred.assign(all.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(k) * 2 * cells),
                all.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(k + 1) * 2 * cells));
    pred_note = "prediction (" + info.model_type + ")";
  }

  RenderResult res;
  Image img;
  if (o.view == "grids") {
    std::vector<Image> row = {r.eogm(fr.eogm, o.cell_px)};
    std::vector<std::string> heads = {"eOGM frame " + std::to_string(o.frame)};
    if (!pred.empty()) {
      row.push_back(r.eogm(pred.data(), pred.data() + spec.cellCount(), spec.rows, spec.cols, o.cell_px));
      heads.push_back(pred_note);
    }
    row.push_back(r.smgm(fr.smgm, o.cell_px));
    heads.push_back("SMGM");
    img = tileGrid({row}, {}, heads, 6, 0, 26);
    res.description = heads.size() == 3 ? "ground-truth eOGM | " + pred_note + " | SMGM" : "eOGM | SMGM";
  } else {
    core::EvidentialGrid shown = fr.eogm;
    if (!pred.empty()) {
      std::copy(pred.begin(), pred.begin() + static_cast<std::ptrdiff_t>(spec.cellCount()), shown.occ.begin());
      std::copy(pred.begin() + static_cast<std::ptrdiff_t>(spec.cellCount()), pred.end(), shown.free.begin());
    }
    core::LabeledCloud cloud;
    if (!o.kitti.empty()) {
      io::KittiReader kr(o.kitti);
      if (static_cast<std::size_t>(o.frame) >= kr.size())
        throw core::Error(o.kitti.string() + ": no sweep for frame " + std::to_string(o.frame) + " (" +
                          std::to_string(kr.size()) + " sweeps)");
      cloud = kr.read(static_cast<std::size_t>(o.frame));
    }
    SceneView v;
    v.eogm = &shown;
    if (!cloud.empty()) v.cloud = &cloud;
    v.agents = &fr.agents;
    img = r.scene(v, o.width, o.height);
    res.description = std::string("3-D chase view: ") + (pred.empty() ? "eOGM" : pred_note) + " on the ground, " +
                      (cloud.empty() ? std::string() : "labeled points, ") + "ground-truth agent boxes, ego";
  }
  writePng(img, o.out);
  res.width = img.width;
  res.height = img.height;
  return res;
}

}  // namespace ogm::eval
