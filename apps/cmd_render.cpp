// `ogmsim render`: comparison images of grids and scenes, headless (eval/render_run.hpp).
#include <cstdio>

#include "apps/command.hpp"
#include "eval/render_run.hpp"

namespace ogm::app {
namespace {

const bool registered = registerCommand(
    {"render", "Render one frame's grids (eOGM, SMGM, a prediction) or a 3-D chase view to a PNG, headless", 70,
     [](CLI::App& sub) -> Runner {
       auto o = std::make_shared<eval::RenderOptions>();
       auto grids = std::make_shared<std::string>(), pred = std::make_shared<std::string>(),
            out = std::make_shared<std::string>();
       sub.add_option("--grids", *grids,
                      "Grids FILE.h5: DIR/grids.h5 of simulate / grid --kitti, or a dataset (generate)")
           ->required();
       sub.add_option("--pred", *pred, "Prediction FILE.h5 (ogmsim predict, or any program) to show beside them");
       sub.add_option("--frame", o->frame, "Frame index in the sequence (0-4 observed, 5-19 predicted)")->required();
       sub.add_option("--split", o->split, "Split of the dataset")->capture_default_str();
       auto kitti = std::make_shared<std::string>();
       sub.add_option("--kitti", *kitti,
                      "SemanticKITTI folder of the same run (simulate --export-kitti): points in the scene view");
       sub.add_option("--start", o->start,
                      "Grids file with --pred: frame where the prediction's 20-frame window starts")
           ->capture_default_str();
       sub.add_option("--sample", o->sample, "Sample index in the split")->capture_default_str();
       sub.add_option("--view", o->view, "grids (eOGM | prediction | SMGM) or scene (3-D chase camera)")
           ->capture_default_str();
       sub.add_option("--cell-px", o->cell_px, "Pixels per grid cell (grids view)")->capture_default_str();
       sub.add_option("--width", o->width, "Image width (scene view) [px]")->capture_default_str();
       sub.add_option("--height", o->height, "Image height (scene view) [px]")->capture_default_str();
       sub.add_option("--out", *out, "Output PNG")->required();
       return [o, grids, pred, out, kitti] {
         o->kitti = *kitti;
         o->grids = *grids;
         o->pred = *pred;
         o->out = *out;
         const auto r = eval::renderRun(*o);
         std::printf("%s: %dx%d, %s\n", out->c_str(), r.width, r.height, r.description.c_str());
         return 0;
       };
     }});

}  // namespace
}  // namespace ogm::app
