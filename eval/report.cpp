#include "eval/report.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/world_state.hpp"
#include "eval/image.hpp"
#include "eval/plot.hpp"
#include "eval/render.hpp"
#include "io/atomic.hpp"

namespace ogm::eval {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The split the samples come from, for the report's prose ("test" when not recorded).
std::string samplesWord(const ReportInput& in) { return in.split.empty() ? std::string("test") : in.split; }

std::string f(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

// "occupied / unknown / free" shares (%) of predicted frames lacking a ground-truth IS class
std::string isMissingCell(const MetricsSummary& s) {
  const auto& v = s.is_missing_in_pred;
  return f("%.1f", 100 * v[0]) + " / " + f("%.1f", 100 * v[1]) + " / " + f("%.1f", 100 * v[2]);
}

// A share, or null where it is undefined (recall(), meanPredMo(), precision() give -1).
json share(double v) { return v < 0 ? json(nullptr) : json(v); }

// Occupied-cell recall, precision and predicted m(O), over all steps and per step.
json occupiedJson(const MetricsSummary& s) {
  auto one = [](const OccupiedCells& o) {
    json j;
    for (int d = 0; d < 2; ++d) {
      const auto ud = static_cast<std::size_t>(d);
      j[d ? "dynamic" : "static"] = {{"gt_cells", o.gt[ud]},
                                     {"held", o.held[ud]},
                                     {"recall", share(o.recall(d))},
                                     {"mean_pred_mo", share(o.meanPredMo(d))}};
    }
    j["predicted_cells"] = o.predicted;
    j["precision"] = share(o.precision());
    return j;
  };
  json j = one(s.occupiedTotal());
  json steps = json::array();
  for (const auto& o : s.occupied) steps.push_back(one(o));
  j["per_step"] = steps;
  return j;
}

json statJson(const Metric& m) {
  json j;
  j["mean"] = m.overall.mean;
  j["stderr"] = m.overall.sem;
  j["samples"] = m.overall.n;
  json ps = json::array(), pse = json::array();
  for (const auto& s : m.per_step) {
    ps.push_back(s.mean);
    pse.push_back(s.sem);
  }
  j["per_step"] = ps;
  j["per_step_stderr"] = pse;
  return j;
}

json cellJson(const CellMetric& m) {
  json j = statJson(m);
  j["cellwise_stderr"] = m.cellwise.sem;
  json c = json::array();
  for (const auto& s : m.per_step_cellwise) c.push_back(s.sem);
  j["per_step_cellwise_stderr"] = c;
  return j;
}

std::string className(int c) { return std::string(core::agentClassName(static_cast<core::AgentClass>(c))); }

double stepTime(const ReportInput& in, int k) { return (k + 1) * in.frame_dt; }
// The step index whose time is `sec` (stepTime's inverse); may fall outside the horizon.
int stepAt(const ReportInput& in, double sec) { return static_cast<int>(std::lround(sec / in.frame_dt)) - 1; }

// Persistence rate at step k (1-based) pooled over classes, NaN when nothing was seen.
double pooledRate(const MetricsSummary& m, int k) {
  std::size_t seen = 0, held = 0;
  for (const auto& cls : m.persistence)
    if (k - 1 < static_cast<int>(cls.size())) {
      seen += cls[static_cast<std::size_t>(k - 1)].seen;
      held += cls[static_cast<std::size_t>(k - 1)].held;
    }
  return seen ? static_cast<double>(held) / static_cast<double>(seen) : std::nan("");
}

void checkInput(const ReportInput& in) {
  in.spec.validate();
  const std::size_t frame = 2 * in.spec.cellCount();
  for (const auto& m : in.models)
    if (m.metrics.steps != (in.models.empty() ? 0 : in.models.front().metrics.steps))
      throw core::Error("eval::writeReport: models scored over different numbers of steps");
  for (const auto& c : in.cases) {
    const int steps = in.models.empty() ? 0 : in.models.front().metrics.steps;
    if (c.gt.size() != frame * static_cast<std::size_t>(c.observed + steps))
      throw core::Error("eval::writeReport: qualitative case " + std::to_string(c.sample) + ": ground truth holds " +
                        std::to_string(c.gt.size()) + " values, expected " +
                        std::to_string(frame * static_cast<std::size_t>(c.observed + steps)) + " for " + in.spec.str());
    if (c.pred.size() != in.models.size())
      throw core::Error("eval::writeReport: qualitative case " + std::to_string(c.sample) + " has " +
                        std::to_string(c.pred.size()) + " predictions for " + std::to_string(in.models.size()) +
                        " models");
    for (const auto& p : c.pred)
      if (p.size() != frame * static_cast<std::size_t>(steps))
        throw core::Error("eval::writeReport: qualitative case " + std::to_string(c.sample) +
                          ": a prediction does not match " + in.spec.str() + " x " + std::to_string(steps) + " steps");
  }
}

}  // namespace

std::string htmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

namespace {

json orNull(double v) { return v >= 0 ? json(v) : json(nullptr); }

json semanticScoresJson(const SemanticScores& s, const std::vector<std::string>& names) {
  json j, acc = json::array(), miou = json::array(), iou = json::object(), iou_all = json::object();
  for (double v : s.accuracy) acc.push_back(orNull(v));
  for (double v : s.miou) miou.push_back(orNull(v));
  for (std::size_t c = 1; c < names.size(); ++c) {  // id 0 (unobserved) is never scored
    json per = json::array();
    for (double v : s.iou[c]) per.push_back(orNull(v));
    iou[names[c]] = per;
    iou_all[names[c]] = orNull(s.iou_all[c]);
  }
  j["accuracy"] = acc;
  j["miou"] = miou;
  j["iou"] = iou;
  j["accuracy_all"] = orNull(s.accuracy_all);
  j["miou_all"] = orNull(s.miou_all);
  j["iou_all"] = iou_all;
  return j;
}

json semanticJson(const SemanticSummary& s) {
  json j = {{"variant", s.variant},
            {"classes", s.classes},
            {"class_names", s.class_names},
            {"samples", s.samples},
            {"scored_cells", "ground-truth SMGM id != 0 (observed), remapped to the model's label variant"},
            {"model", semanticScoresJson(s.model, s.class_names)},
            {"persistence", semanticScoresJson(s.persistence, s.class_names)}};
  if (s.has_observed_only) {
    j["model_observed"] = semanticScoresJson(s.model_observed, s.class_names);
    j["persistence_latest"] = semanticScoresJson(s.persistence_latest, s.class_names);
  }
  return j;
}

// Accuracy / mIoU at 0.5, 1.0, 1.5 s and over all steps, "—" where undefined.
std::vector<std::string> semanticCells(const ReportInput& in, const SemanticScores& s) {
  std::vector<std::string> out;
  auto pct = [](double v) { return v >= 0 ? f("%.1f", 100 * v) : std::string("—"); };
  for (const auto* series : {&s.accuracy, &s.miou}) {
    for (double sec : {0.5, 1.0, 1.5}) {
      const int k = stepAt(in, sec);
      out.push_back(k >= 0 && k < static_cast<int>(series->size()) ? pct((*series)[static_cast<std::size_t>(k)])
                                                                   : std::string("—"));
    }
  }
  out.push_back(pct(s.accuracy_all));
  out.push_back(pct(s.miou_all));
  return out;
}

// One row per model with a semantic forecast and forecast kind: the module, then persistence.
struct SemanticRow {
  std::string model, variant, forecast;
  std::vector<std::string> cells;
};
std::vector<SemanticRow> semanticRows(const ReportInput& in) {
  std::vector<SemanticRow> rows;
  for (const auto& m : in.models) {
    if (!m.semantic) continue;
    rows.push_back({m.name, m.semantic->variant, "semantic module", semanticCells(in, m.semantic->model)});
    rows.push_back(
        {m.name, m.semantic->variant, "last observed SMGM held", semanticCells(in, m.semantic->persistence)});
    if (m.semantic->has_observed_only) {
      rows.push_back({m.name, m.semantic->variant, "semantic module, observed classes only",
                      semanticCells(in, m.semantic->model_observed)});
      rows.push_back({m.name, m.semantic->variant, "latest observation of each cell held",
                      semanticCells(in, m.semantic->persistence_latest)});
    }
  }
  return rows;
}

}  // namespace

json metricsJson(const ReportInput& in) {
  json j;
  j["provenance"] = in.provenance;
  j["config"] = in.config;
  j["data"] = in.data_file;
  j["split"] = in.split;
  j["grid"] = {{"rows", in.spec.rows}, {"cols", in.spec.cols}, {"resolution", in.spec.resolution}};
  const int steps = in.models.empty() ? 0 : in.models.front().metrics.steps;
  j["steps"] = steps;
  json times = json::array();
  for (int k = 0; k < steps; ++k) times.push_back(stepTime(in, k));
  j["step_seconds"] = times;
  j["samples"] = in.models.empty() ? 0 : in.models.front().metrics.samples;
  json order = json::array(), models = json::object();
  for (const auto& m : in.models) {
    order.push_back(m.name);
    json e;
    e["kind"] = m.kind;
    e["source"] = m.source;
    e["samples"] = m.metrics.samples;
    e["latency_ms"] = m.latency_ms >= 0 ? json(m.latency_ms) : json(nullptr);
    e["mse"] = cellJson(m.metrics.mse);
    e["is"] = statJson(m.metrics.is);
    e["dynamic_mse"] = cellJson(m.metrics.dynamic_mse);
    if (!m.per_sample.empty()) {  // each scored sample's step means, in split order: paired comparisons
      json mse = json::array(), is = json::array(), dyn = json::array();
      for (const auto& s : m.per_sample) {
        mse.push_back(s.mse);
        is.push_back(s.is);
        dyn.push_back(s.dynamic_mse);
      }
      e["per_sample"] = {{"mse", mse}, {"is", is}, {"dynamic_mse", dyn}};
    }
    json miss = json::object();
    for (std::size_t c = 0; c < 3; ++c) miss[kIsClassNames[c]] = m.metrics.is_missing_in_pred[c];
    e["is_missing_in_pred"] = miss;
    e["occupied_cells"] = occupiedJson(m.metrics);
    json op = json::object();
    for (int c = 0; c < core::kNumAgentClasses; ++c) {
      json cj, seen = json::array(), held = json::array(), rate = json::array(), se = json::array();
      for (const auto& p : m.metrics.persistence[static_cast<std::size_t>(c)]) {
        seen.push_back(p.seen);
        held.push_back(p.held);
        rate.push_back(p.seen ? json(p.rate()) : json(nullptr));
        se.push_back(p.seen ? json(p.semRate()) : json(nullptr));
      }
      cj["seen"] = seen;
      cj["held"] = held;
      cj["rate"] = rate;
      cj["rate_stderr"] = se;
      const Persistence t = m.metrics.persistenceTotal(c);
      cj["total"] = {{"seen", t.seen}, {"held", t.held}, {"rate", t.seen ? json(t.rate()) : json(nullptr)}};
      op[className(c)] = cj;
    }
    e["object_persistence"] = op;
    if (m.semantic) e["semantic_forecast"] = semanticJson(*m.semantic);
    models[m.name] = e;
  }
  j["model_order"] = order;
  j["models"] = models;
  return j;
}

std::string markdownTable(const ReportInput& in) {
  std::ostringstream o;
  const std::size_t n = in.models.empty() ? 0 : in.models.front().metrics.samples;
  o << "# Evaluation: " << in.data_file << (in.split.empty() ? "" : " (" + in.split + ")") << "\n\n";
  o << "| model | MSE ×10⁻² | IS | dynamic MSE ×10⁻³ | latency [ms] |\n| --- | --- | --- | --- | --- |\n";
  for (const auto& m : in.models) {
    const auto& s = m.metrics;
    o << "| " << m.name << " | " << f("%.3f", 100 * s.mse.overall.mean) << " ± " << f("%.3f", 100 * s.mse.overall.sem)
      << " (cell ± " << f("%.4f", 100 * s.mse.cellwise.sem) << ") | " << f("%.2f", s.is.overall.mean) << " ± "
      << f("%.2f", s.is.overall.sem) << " | " << f("%.3f", 1000 * s.dynamic_mse.overall.mean) << " ± "
      << f("%.3f", 1000 * s.dynamic_mse.overall.sem) << " (cell ± " << f("%.4f", 1000 * s.dynamic_mse.cellwise.sem)
      << ") | " << (m.latency_ms >= 0 ? f("%.1f", m.latency_ms) : std::string("—")) << " |\n";
  }
  o << "\nMean over " << n << " " << samplesWord(in)
    << " samples × predicted frames. ± is the standard error over samples; \"cell ±\" is the cell-wise "
       "standard error the paper reports (over samples × frames × cells). Lower is better for all three.\n\n";
  o << "## IS: predicted frames lacking a class the ground truth has (%)\n\n"
    << "Each such frame adds 2 (H + W) to its IS: a prediction that hedges (never reaches the occupied "
       "threshold) scores a high IS even where its MSE is low.\n\n"
    << "| model | occupied / unknown / free |\n| --- | --- |\n";
  for (const auto& m : in.models) o << "| " << m.name << " | " << isMissingCell(m.metrics) << " |\n";
  o << "\n## Occupied cells (ground-truth p(O) >= the IS occupied threshold, all steps)\n\n"
    << "Recall: the share the prediction calls occupied too; mean m(O): the prediction's there.\n\n"
    << "| model | static recall | static mean m(O) | dynamic recall | dynamic mean m(O) | precision |\n"
    << "| --- | --- | --- | --- | --- | --- |\n";
  for (const auto& m : in.models) {
    const OccupiedCells t = m.metrics.occupiedTotal();
    auto cell = [](double v) { return v < 0 ? std::string("–") : f("%.3f", v); };
    o << "| " << m.name << " | " << cell(t.recall(0)) << " | " << cell(t.meanPredMo(0)) << " | " << cell(t.recall(1))
      << " | " << cell(t.meanPredMo(1)) << " | " << cell(t.precision()) << " |\n";
  }
  o << "\n## Object persistence (share of moving objects the ground truth sees that the prediction keeps)\n\n";
  o << "| model | class | 0.5 s | 1.0 s | 1.5 s | all steps (seen) |\n| --- | --- | --- | --- | --- | --- |\n";
  for (const auto& m : in.models)
    for (int c = 0; c < core::kNumAgentClasses; ++c) {
      const auto& v = m.metrics.persistence[static_cast<std::size_t>(c)];
      const Persistence t = m.metrics.persistenceTotal(c);
      if (!t.seen) continue;
      auto at = [&](double sec) {
        const int k = stepAt(in, sec);
        if (k < 0 || k >= static_cast<int>(v.size()) || !v[static_cast<std::size_t>(k)].seen) return std::string("—");
        return f("%.2f", v[static_cast<std::size_t>(k)].rate());
      };
      o << "| " << m.name << " | " << className(c) << " | " << at(0.5) << " | " << at(1.0) << " | " << at(1.5) << " | "
        << f("%.2f", t.rate()) << " (" << t.seen << ") |\n";
    }
  if (const auto rows = semanticRows(in); !rows.empty()) {
    o << "\n## Semantic forecast (predicted SMGMs against the dataset's, observed cells; %)\n\n"
      << "| model | labels | forecast | accuracy 0.5 s | 1.0 s | 1.5 s | mIoU 0.5 s | 1.0 s | 1.5 s | accuracy, all "
         "steps | mIoU, all steps |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (const auto& r : rows) {
      o << "| " << r.model << " | " << r.variant << " | " << r.forecast;
      for (const auto& c : r.cells) o << " | " << c;
      o << " |\n";
    }
  }
  return o.str();
}

ReportOutput writeReport(const ReportInput& in, const fs::path& dir) {
  checkInput(in);
  ReportOutput res;
  fs::path parent = dir.parent_path();
  if (!parent.empty()) io::ensureWritableDir(parent);
  io::AtomicPath out(dir);
  fs::create_directories(out.tmp());
  const fs::path d = out.tmp();
  const int steps = in.models.empty() ? 0 : in.models.front().metrics.steps;

  const json mj = metricsJson(in);
  io::writeFileAtomic(d / "metrics.json", mj.dump(2) + "\n");
  res.files.push_back("metrics.json");
  const std::string table = markdownTable(in);
  io::writeFileAtomic(d / "table.md", table);
  res.files.push_back("table.md");

  // per_step.csv
  {
    std::ostringstream o;
    o << "model,step,time_s,mse,mse_stderr,mse_cellwise_stderr,is,is_stderr,dynamic_mse,dynamic_mse_stderr,"
         "dynamic_mse_cellwise_stderr";
    for (int c = 0; c < core::kNumAgentClasses; ++c) o << ",persistence_" << className(c);
    o << "\n";
    for (const auto& m : in.models)
      for (int k = 0; k < steps; ++k) {
        const auto ks = static_cast<std::size_t>(k);
        const auto& s = m.metrics;
        o << m.name << "," << k + 1 << "," << f("%.2f", stepTime(in, k)) << "," << f("%.8g", s.mse.per_step[ks].mean)
          << "," << f("%.8g", s.mse.per_step[ks].sem) << "," << f("%.8g", s.mse.per_step_cellwise[ks].sem) << ","
          << f("%.8g", s.is.per_step[ks].mean) << "," << f("%.8g", s.is.per_step[ks].sem) << ","
          << f("%.8g", s.dynamic_mse.per_step[ks].mean) << "," << f("%.8g", s.dynamic_mse.per_step[ks].sem) << ","
          << f("%.8g", s.dynamic_mse.per_step_cellwise[ks].sem);
        for (int c = 0; c < core::kNumAgentClasses; ++c) {
          const auto& p = s.persistence[static_cast<std::size_t>(c)][ks];
          o << ",";
          if (p.seen) o << f("%.6g", p.rate());
        }
        o << "\n";
      }
    io::writeFileAtomic(d / "per_step.csv", o.str());
    res.files.push_back("per_step.csv");
  }

  // Curves: one line per model against prediction time.
  struct Curve {
    const char* file;
    const char* title;
    const char* ylabel;
    int which;
    double scale;
  };
  const Curve curves[] = {{"mse.png", "MSE of p(O)", "MSE x 10#u-2#d", 0, 100.0},
                          {"is.png", "Image similarity (lower is better)", "IS [cells]", 1, 1.0},
                          {"dynamic_mse.png", "Dynamic MSE", "dynamic MSE x 10#u-3#d", 2, 1000.0},
                          {"persistence.png", "Object persistence (all classes)", "share of objects held", 3, 1.0}};
  for (const auto& cv : curves) {
    std::vector<PlotSeries> series;
    for (const auto& m : in.models) {
      PlotSeries s;
      s.name = m.name;
      for (int k = 0; k < steps; ++k) {
        const auto ks = static_cast<std::size_t>(k);
        s.x.push_back(stepTime(in, k));
        const Stat* st = cv.which == 0   ? &m.metrics.mse.per_step[ks]
                         : cv.which == 1 ? &m.metrics.is.per_step[ks]
                         : cv.which == 2 ? &m.metrics.dynamic_mse.per_step[ks]
                                         : nullptr;
        if (st) {
          s.y.push_back(cv.scale * st->mean);
          s.err.push_back(cv.scale * st->sem);
        } else {
          s.y.push_back(pooledRate(m.metrics, k + 1));
        }
      }
      series.push_back(std::move(s));
    }
    PlotSpec ps;
    ps.title = cv.title;
    ps.xlabel = "prediction time [s]";
    ps.ylabel = cv.ylabel;
    writeLinePlot(series, ps, d / cv.file);
    res.files.push_back(cv.file);
  }

  // Qualitative figures and animations (OSMesa).
  std::vector<std::string> figures, videos;
  bool rendered = false;
  if (!in.cases.empty()) {
    try {
      Renderer r;
      rendered = true;
      const int H = in.spec.rows, W = in.spec.cols, px = std::max(1, in.report.cell_pixels);
      const std::size_t cells = in.spec.cellCount(), frame = 2 * cells;
      auto tile = [&](const float* eogm) { return r.eogm(eogm, eogm + cells, H, W, px); };
      for (const auto& c : in.cases) {
        // rows: ground truth, then each model; columns: observed frames, then the chosen steps
        std::vector<std::vector<Image>> tiles;
        std::vector<std::string> rows = {"ground truth"}, cols;
        for (int t = 0; t < c.observed; ++t) cols.push_back(f("%.1f s", (t - c.observed + 1) * in.frame_dt));
        std::vector<Image> gt_row;
        for (int t = 0; t < c.observed; ++t) gt_row.push_back(tile(c.gt.data() + static_cast<std::size_t>(t) * frame));
        std::vector<int> ks;
        for (int k : in.report.qualitative_steps)
          if (k >= 1 && k <= steps) ks.push_back(k);
        for (int k : ks) {
          cols.push_back(f("+%.1f s", k * in.frame_dt));
          gt_row.push_back(tile(c.gt.data() + static_cast<std::size_t>(c.observed + k - 1) * frame));
        }
        tiles.push_back(std::move(gt_row));
        for (std::size_t mi = 0; mi < in.models.size(); ++mi) {
          rows.push_back(in.models[mi].name);
          std::vector<Image> row(static_cast<std::size_t>(c.observed));  // blank under the observed frames
          for (int k : ks) row.push_back(tile(c.pred[mi].data() + static_cast<std::size_t>(k - 1) * frame));
          tiles.push_back(std::move(row));
        }
        const std::string name = "qualitative_" + std::to_string(c.sample) + ".png";
        writePng(tileGrid(tiles, rows, cols, 4, 150, 24), d / name);
        figures.push_back(name);
        res.files.push_back(name);

        // animation: ground truth beside each model over all frames
        std::vector<Image> frames;
        std::vector<std::string> heads = {"ground truth"};
        for (const auto& m : in.models) heads.push_back(m.name);
        for (int t = 0; t < c.observed + steps; ++t) {
          const bool obs = t < c.observed;
          std::vector<Image> row = {tile(c.gt.data() + static_cast<std::size_t>(t) * frame)};
          for (std::size_t mi = 0; mi < in.models.size(); ++mi)
            row.push_back(obs ? tile(c.gt.data() + static_cast<std::size_t>(t) * frame)
                              : tile(c.pred[mi].data() + static_cast<std::size_t>(t - c.observed) * frame));
          const Image tiles_img = tileGrid({row}, {}, heads, 4, 0, 24, {0, 0, 0}, {255, 255, 255});
          Image fr(tiles_img.width, tiles_img.height + 24, {0, 0, 0});  // room for the time label
          paste(fr, tiles_img, 0, 0);
          drawText(fr, f("t = %+.1f s", (t - c.observed + 1) * in.frame_dt) + (obs ? " (observed)" : " (predicted)"), 6,
                   fr.height - 8, 0.5, {255, 255, 255});
          frames.push_back(std::move(fr));
        }
        const std::string vname = "animation_" + std::to_string(c.sample) + ".mp4";
        if (writeVideo(frames, in.report.frame_rate, d / vname)) {
          videos.push_back(vname);
          res.files.push_back(vname);
        } else {
          // no video writer: the frames as a strip of PNGs instead
          const std::string sname = "animation_" + std::to_string(c.sample) + ".png";
          std::vector<std::vector<Image>> strip;
          for (auto& fr : frames) strip.push_back({fr});
          writePng(tileGrid(strip, {}, {}, 2, 0, 0, {0, 0, 0}), d / sname);
          figures.push_back(sname);
          res.files.push_back(sname);
          res.warnings.push_back("no MP4 writer in OpenCV's FFmpeg: " + sname + " holds the animation frames");
        }
      }
    } catch (const core::Error& e) {
      if (rendered) throw;
      res.warnings.push_back(std::string("qualitative figures skipped: ") + e.what());
    }
  }

  // index.html
  {
    std::ostringstream h;
    h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>ogmsim evaluation</title>\n"
      << "<style>body{font-family:sans-serif;margin:2em;max-width:1400px}table{border-collapse:collapse}"
         "td,th{border:1px solid #999;padding:4px 8px;text-align:right}td:first-child,th:first-child{text-align:left}"
         "img,video{max-width:100%}</style></head><body>\n";
    h << "<h1>Evaluation of " << htmlEscape(in.data_file) << (in.split.empty() ? "" : " (" + htmlEscape(in.split) + ")")
      << "</h1>\n";
    h << "<p>" << (in.models.empty() ? 0 : in.models.front().metrics.samples) << " " << htmlEscape(samplesWord(in))
      << " samples, " << steps << " predicted frames at " << f("%.2f", in.frame_dt) << " s, grid "
      << htmlEscape(in.spec.str())
      << ". Files: <a href=\"metrics.json\">metrics.json</a>, <a href=\"table.md\">table.md</a>, "
         "<a href=\"per_step.csv\">per_step.csv</a>.</p>\n";
    h << "<h2>Metrics</h2>\n<table><tr><th>model</th><th>kind</th><th>MSE ×10⁻²</th><th>IS</th><th>IS: frames lacking "
         "occupied / unknown / free [%]</th><th>dynamic MSE ×10⁻³</th><th>latency [ms]</th></tr>\n";
    for (const auto& m : in.models) {
      const auto& s = m.metrics;
      h << "<tr><td>" << htmlEscape(m.name) << "</td><td>" << htmlEscape(m.kind) << "</td><td>"
        << f("%.3f", 100 * s.mse.overall.mean) << " ± " << f("%.3f", 100 * s.mse.overall.sem) << " (cell ± "
        << f("%.4f", 100 * s.mse.cellwise.sem) << ")</td><td>" << f("%.2f", s.is.overall.mean) << " ± "
        << f("%.2f", s.is.overall.sem) << "</td><td>" << isMissingCell(s) << "</td><td>"
        << f("%.3f", 1000 * s.dynamic_mse.overall.mean) << " ± " << f("%.3f", 1000 * s.dynamic_mse.overall.sem)
        << " (cell ± " << f("%.4f", 1000 * s.dynamic_mse.cellwise.sem) << ")</td><td>"
        << (m.latency_ms >= 0 ? f("%.1f", m.latency_ms) : std::string("—")) << "</td></tr>\n";
    }
    h << "</table>\n<p>± standard error over samples; cell ± the cell-wise standard error the paper reports.</p>\n";
    h << "<h2>Object persistence</h2>\n<table><tr><th>model</th>";
    for (int c = 0; c < core::kNumAgentClasses; ++c) h << "<th>" << className(c) << "</th>";
    h << "</tr>\n";
    for (const auto& m : in.models) {
      h << "<tr><td>" << htmlEscape(m.name) << "</td>";
      for (int c = 0; c < core::kNumAgentClasses; ++c) {
        const Persistence t = m.metrics.persistenceTotal(c);
        h << "<td>" << (t.seen ? f("%.2f", t.rate()) + " (" + std::to_string(t.seen) + ")" : std::string("—"))
          << "</td>";
      }
      h << "</tr>\n";
    }
    h << "</table>\n<p>Share of moving objects seen by the ground truth that the prediction keeps, all steps "
         "pooled (objects counted).</p>\n";
    if (const auto rows = semanticRows(in); !rows.empty()) {
      h << "<h2>Semantic forecast</h2>\n<table><tr><th>model</th><th>forecast</th><th>accuracy 0.5 s</th><th>1.0 "
           "s</th><th>1.5 s</th><th>mIoU 0.5 s</th><th>1.0 s</th><th>1.5 s</th><th>accuracy, all</th><th>mIoU, "
           "all</th></tr>\n";
      for (const auto& r : rows) {
        h << "<tr><td>" << htmlEscape(r.model) << "</td><td>" << r.forecast << "</td>";
        for (const auto& c : r.cells) h << "<td>" << c << "</td>";
        h << "</tr>\n";
      }
      h << "</table>\n<p>Predicted SMGMs (argmax) against the dataset's, in %, on the cells the ground truth "
           "observes, in the model's label variant; mIoU over the classes that occur.</p>\n";
    }
    h << "<h2>Per prediction step</h2>\n";
    for (const auto& cv : curves) h << "<img src=\"" << cv.file << "\" alt=\"" << cv.title << "\">\n";
    if (!figures.empty() || !videos.empty()) h << "<h2>Qualitative cases</h2>\n";
    for (std::size_t i = 0; i < in.cases.size(); ++i) {
      const std::string s = std::to_string(in.cases[i].sample);
      h << "<h3>Sample " << s << "</h3>\n";
      for (const auto& fig : figures)
        if (fig.find("_" + s + ".png") != std::string::npos)
          h << "<img src=\"" << fig << "\" alt=\"" << fig << "\"><br>\n";
      for (const auto& v : videos)
        if (v == "animation_" + s + ".mp4")
          h << "<video src=\"" << v << "\" controls loop muted autoplay></video><br>\n";
    }
    for (const auto& w : res.warnings) h << "<p><em>" << htmlEscape(w) << "</em></p>\n";
    h << "<h2>Provenance</h2>\n<pre>" << htmlEscape(in.provenance.dump(2)) << "</pre>\n</body></html>\n";
    io::writeFileAtomic(d / "index.html", h.str());
    res.files.push_back("index.html");
  }
  out.commit();
  return res;
}

}  // namespace ogm::eval
