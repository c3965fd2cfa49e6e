// `ogmsim grid --kitti DIR --out FILE.h5 [--labels ogmsim|semantickitti|FILE] [--mount-height M]
//  [--grid PRESET|YAML] [--dataset FILE.h5 [--stride K] [--split S]] [--frames N]`
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <memory>

#include "apps/command.hpp"
#include "pipeline/grid_kitti.hpp"

namespace ogm::app {
namespace {

struct GridArgs {
  std::string kitti, out, labels, grid = "default", dataset, split = "test";
  double mount_height = 0;
  int stride = 20, frames = -1;
};

const bool registered = registerCommand(
    {"grid", "Build eOGMs, SMGMs and dynamic masks from SemanticKITTI-layout sweeps (real ones included)", 20,
     [](CLI::App& sub) -> Runner {
       auto a = std::make_shared<GridArgs>();
       sub.add_option("--kitti", a->kitti, "Sequence folder: velodyne/, labels/, poses.txt, calib.txt, times.txt")
           ->required();
       sub.add_option("--out", a->out, "Grids file (HDF5: eogm, smgm, dynamic_mask, ego_pose, ...), written atomically")
           ->required();
       sub.add_option("--labels", a->labels,
                      "Label ids: 'ogmsim' (fine classes 0..23), 'semantickitti' (10 car ... 252 moving-car ...) or a "
                      "YAML map file (default: from a labels.yaml beside the sweeps)");
       auto* mh = sub.add_option("--mount-height", a->mount_height,
                                 "Sensor height above the ground [m] (KITTI's calibration lacks it; default: "
                                 "ogmsim.yaml's mount, else 1.73)");
       sub.add_option("--grid", a->grid, "Grid-builder configuration: 'default', 'per-sweep' or a YAML file");
       sub.add_option("--dataset", a->dataset,
                      "Also write the dataset layout (20-frame windows) to this HDF5 file, for predict/evaluate");
       sub.add_option("--stride", a->stride, "Frames between dataset windows")->check(CLI::PositiveNumber);
       sub.add_option("--split", a->split, "Dataset split of the windows (train, val, test)");
       sub.add_option("--frames", a->frames, "Read at most N frames")->check(CLI::PositiveNumber);
       return [a, mh] {
         pipeline::GridKittiOptions o;
         o.kitti = a->kitti;
         o.out = a->out;
         o.labels = a->labels;
         if (mh->count() > 0) o.mount_height = a->mount_height;
         o.grid = a->grid;
         o.dataset = a->dataset;
         o.stride = a->stride;
         o.split = a->split;
         o.max_frames = a->frames;
         if (::isatty(2) && spdlog::get_level() <= spdlog::level::info) {
           o.progress = [](std::size_t i, std::size_t n) {
             if ((i + 1) % 10 == 0 || i + 1 == n) {
               std::fprintf(stderr, "\rgrid: frame %zu/%zu", i + 1, n);
               if (i + 1 == n) std::fprintf(stderr, "\n");
             }
           };
         }
         const auto r = pipeline::runGridKitti(o);
         const auto& g = r.summary["ground_removal"];
         spdlog::info("grid: {} frames ({} labels), {} windows; ground precision {} recall {}; wrote {}", r.frames,
                      r.summary.value("labels", ""), r.windows, g.contains("precision") ? g["precision"].dump() : "-",
                      g.contains("recall") ? g["recall"].dump() : "-", o.out.string());
         return 0;
       };
     }});

}  // namespace
}  // namespace ogm::app
