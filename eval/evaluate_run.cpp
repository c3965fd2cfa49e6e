#include "eval/evaluate_run.hpp"

#include <algorithm>
#include <chrono>
#include <numeric>
#include <set>
#include <thread>

#include "core/error.hpp"
#include "eval/baselines.hpp"
#include "eval/semantic_metrics.hpp"
#include "io/atomic.hpp"
#include "io/dataset.hpp"
#include "io/predictions.hpp"

namespace ogm::eval {

namespace fs = std::filesystem;

const std::vector<std::string>& baselineNames() {
  static const std::vector<std::string> n = {"persistence", "constant_velocity", "ego_motion_persistence",
                                             "oracle_motion"};
  return n;
}

namespace {

struct Scored {
  std::string name, kind, source;
  double latency_ms = -1;
  int baseline = -1;  // index into baselineNames(), or -1 for a file
  std::unique_ptr<io::PredictionReader> reader;
  std::vector<MetricsAccumulator> acc;  // one per thread
  int sem_classes = 0;                  // K of the file's pred_smgm; 0 = none
  core::LabelVariant variant = core::LabelVariant::kFull;
  std::vector<SemanticAccumulator> sem;  // one per thread, when sem_classes > 0
  double baseline_ms = 0;                // summed baseline time
  std::vector<SampleScores> per_sample;  // by sample index: threads write distinct entries
};

constexpr int kOracleBaseline = 3;  // index of oracle_motion in baselineNames()

/// `truth` is read by ego-motion persistence (its observed poses) and by the oracle.
std::vector<float> runBaseline(int which, const float* observed, int obs, const core::GridSpec& g, int steps,
                               const core::EvalConfig& cfg, const OracleInput& truth) {
  switch (which) {
    case 0:
      return persistenceBaseline(observed, obs, g.rows, g.cols, steps);
    case 1:
      return constantVelocityBaseline(observed, obs, g.rows, g.cols, steps, cfg.flow);
    case 2:
      return egoMotionPersistenceBaseline(observed, truth.ego_pose, obs, g, steps);
    default:
      return oracleMotionBaseline(observed, obs, truth, g, steps);
  }
}

/// Sample i of a batch read with ego_pose and agents, as the oracle reads it.
OracleInput truthOf(const io::SampleBatch& b, std::size_t i) {
  OracleInput t;
  const auto T = static_cast<std::size_t>(b.frames), M = static_cast<std::size_t>(b.max_agents);
  t.ego_pose = b.ego_pose.data() + i * T * 3;
  t.max_agents = b.max_agents;
  if (M > 0) {
    t.agents = b.agents.data() + i * T * M * io::kAgentFields;
    t.agents_valid = b.agents_valid.data() + i * T * M;
  }
  return t;
}

}  // namespace

namespace {

// checkEvaluateInput on a dataset already open (evaluateRun reads it next).
std::size_t checkInput(const EvaluateOptions& o, const io::DatasetReader& data) {
  const io::Split split = io::splitFromName(o.split);
  const int frames = data.attributes().sequence_length;
  if (frames - core::kObservedFrames < 1)
    throw core::Error(o.data.string() + ": sequences of " + std::to_string(frames) +
                      " frames leave nothing to predict");
  std::size_t n = data.size(split);
  if (n == 0) throw core::Error(o.data.string() + ": split '" + o.split + "' is empty");
  if (o.max_samples > 0) n = std::min(n, o.max_samples);
  for (const std::size_t idx : o.config.report.qualitative_samples)
    if (idx >= n)
      throw core::Error("evaluate: qualitative sample " + std::to_string(idx) + " is out of range (split '" + o.split +
                        "' of " + o.data.string() + ": " + std::to_string(n) + " samples scored)");
  return n;
}

}  // namespace

std::size_t checkEvaluateInput(const EvaluateOptions& o) { return checkInput(o, io::DatasetReader(o.data)); }

EvaluateResult evaluateRun(const EvaluateOptions& o) {
  io::DatasetReader data(o.data);
  const std::size_t n = checkInput(o, data);
  const io::Split split = io::splitFromName(o.split);
  const auto& attrs = data.attributes();
  const core::GridSpec spec = attrs.grid;
  const int frames = attrs.sequence_length, obs = core::kObservedFrames, steps = frames - obs;
  const int threads = std::max(1, o.threads);

  // What to score: prediction files first (their order), then the baselines.
  std::vector<Scored> scored;
  std::set<std::string> names;
  auto unique = [&](std::string base) {
    std::string s = base;
    for (int k = 2; names.count(s); ++k) s = base + "_" + std::to_string(k);
    names.insert(s);
    return s;
  };
  for (const auto& p : o.predictions) {
    Scored s;
    s.reader = std::make_unique<io::PredictionReader>(p.file);
    const auto& info = s.reader->info();
    const std::string f = p.file.string();
    if (info.grid != spec)
      throw core::Error(f + ": predictions on a " + info.grid.str() + " grid, but " + o.data.string() + " has " +
                        spec.str());
    if (info.predicted_frames != steps || info.observed_frames != obs)
      throw core::Error(f + ": predicts " + std::to_string(info.predicted_frames) + " frames from " +
                        std::to_string(info.observed_frames) + ", the data needs " + std::to_string(steps) + " from " +
                        std::to_string(obs));
    if (!info.split.empty() && info.split != o.split)
      throw core::Error(f + ": predictions of split '" + info.split + "', evaluating '" + o.split + "'");
    if (s.reader->size() < n)
      throw core::Error(f + ": " + std::to_string(s.reader->size()) + " predictions for " + std::to_string(n) +
                        " samples of split '" + o.split + "'");
    // A file covers the whole split, except the ones `evaluate --model` predicts for the
    // first --max-samples samples only (kind "model").
    if (s.reader->size() != data.size(split) && !(p.kind == "model" && s.reader->size() == n))
      throw core::Error(f + ": " + std::to_string(s.reader->size()) + " predictions, but split '" + o.split + "' of " +
                        o.data.string() + " has " + std::to_string(data.size(split)) + " samples");
    if (info.num_classes > 0) {
      s.variant = core::variantFromName(info.label_variant);
      if (info.num_classes != core::numClasses(s.variant))
        throw core::Error(f + ": pred_smgm has " + std::to_string(info.num_classes) + " classes, label variant '" +
                          info.label_variant + "' has " + std::to_string(core::numClasses(s.variant)));
      s.sem_classes = info.num_classes;
    }
    s.name = unique(p.name.empty() ? p.file.stem().string() : p.name);
    s.kind = p.kind;
    s.source = p.source.empty() ? f : p.source;
    if (p.latency_ms >= 0) {
      s.latency_ms = p.latency_ms;
    } else {
      const auto lat = s.reader->latencyMs();
      if (!lat.empty()) s.latency_ms = std::accumulate(lat.begin(), lat.end(), 0.0) / static_cast<double>(lat.size());
    }
    scored.push_back(std::move(s));
  }
  for (const auto& b : o.baselines) {
    const auto& bn = baselineNames();
    const auto it = std::find(bn.begin(), bn.end(), b);
    if (it == bn.end())
      throw core::Error("evaluate: unknown baseline '" + b +
                        "' (known: persistence, constant_velocity, ego_motion_persistence, oracle_motion, or none)");
    Scored s;
    s.baseline = static_cast<int>(it - bn.begin());
    s.name = unique(b);
    s.kind = s.baseline == kOracleBaseline ? "oracle" : "baseline";
    scored.push_back(std::move(s));
  }
  if (scored.empty()) throw core::Error("evaluate: nothing to score (no --model, no --pred, baselines none)");
  // Fail on the output folder before the long part.
  {
    fs::path parent = o.out.parent_path();
    if (parent.empty()) parent = ".";
    io::ensureWritableDir(parent);
  }
  bool any_semantic = false;
  for (auto& s : scored) {
    s.per_sample.resize(n);
    for (int t = 0; t < threads; ++t) {
      s.acc.emplace_back(spec, steps, o.config.metrics);
      if (s.sem_classes > 0) {
        s.sem.emplace_back(spec, steps, s.variant);
        any_semantic = true;
      }
    }
  }

  // Qualitative cases: the samples with the most dynamic cells over the horizon.
  std::vector<std::pair<std::size_t, std::size_t>> dyn_count;  // (count, index)
  const std::size_t cells = spec.cellCount(), frame = 2 * cells;
  const std::size_t batch_size = 16;
  for (std::size_t first = 0; first < n; first += batch_size) {
    const std::size_t count = std::min(batch_size, n - first);
    const io::SampleBatch b = data.read(split, first, count,
                                        io::kFieldEogm | io::kFieldDynamicMask | io::kFieldAgents | io::kFieldEgoPose |
                                            (any_semantic ? io::kFieldSmgm : 0u));
    std::vector<std::vector<std::vector<float>>> preds(scored.size(), std::vector<std::vector<float>>(count));
    std::vector<std::vector<std::vector<std::uint8_t>>> labels(scored.size(),
                                                               std::vector<std::vector<std::uint8_t>>(count));
    auto labels_observed = labels;  // argmax over the observed classes 1..K-1
    for (std::size_t si = 0; si < scored.size(); ++si)
      if (scored[si].reader)
        for (std::size_t i = 0; i < count; ++i) {
          preds[si][i] = scored[si].reader->eogm(first + i);
          if (scored[si].sem_classes > 0) {  // the reader is not thread-safe: read (and reduce) here
            const auto probs = scored[si].reader->smgm(first + i);
            labels[si][i] = argmaxLabels(probs.data(), steps, scored[si].sem_classes, cells);
            labels_observed[si][i] = argmaxLabels(probs.data(), steps, scored[si].sem_classes, cells, 1);
          }
        }
    std::vector<std::vector<double>> bl_ms(static_cast<std::size_t>(threads), std::vector<double>(scored.size(), 0.0));
    auto work = [&](int t) {
      for (std::size_t i = static_cast<std::size_t>(t); i < count; i += static_cast<std::size_t>(threads)) {
        const float* seq = b.eogm.data() + i * static_cast<std::size_t>(frames) * frame;
        const std::uint8_t* smgm =
            any_semantic ? b.smgm.data() + i * static_cast<std::size_t>(frames) * cells : nullptr;
        // the latest observation of each cell, one per sample for every model that forecasts SMGMs
        const auto latest = any_semantic ? core::latestObservedLabels(smgm, obs, cells) : std::vector<std::uint8_t>{};
        SampleView v;
        v.gt_eogm = seq + static_cast<std::size_t>(obs) * frame;
        v.dynamic_mask = b.dynamic_mask.data() + (i * static_cast<std::size_t>(frames) + obs) * cells;
        v.max_agents = b.max_agents;
        if (b.max_agents > 0) {
          v.agents = b.agents.data() + (i * frames + obs) * static_cast<std::size_t>(b.max_agents) * 8;
          v.agents_valid = b.agents_valid.data() + (i * frames + obs) * static_cast<std::size_t>(b.max_agents);
        }
        for (std::size_t si = 0; si < scored.size(); ++si) {
          auto& s = scored[si];
          if (s.baseline >= 0) {
            const auto t0 = std::chrono::steady_clock::now();
            // the oracle reads the future; the others the observed frames only
            preds[si][i] = runBaseline(s.baseline, seq, obs, spec, steps, o.config, truthOf(b, i));
            bl_ms[static_cast<std::size_t>(t)][si] +=
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
          }
          v.pred_eogm = preds[si][i].data();
          s.per_sample[first + i] = s.acc[static_cast<std::size_t>(t)].add(v);
          if (s.sem_classes > 0) {
            s.sem[static_cast<std::size_t>(t)].add(smgm + static_cast<std::size_t>(obs) * cells,
                                                   smgm + static_cast<std::size_t>(obs - 1) * cells,
                                                   labels[si][i].data(), labels_observed[si][i].data(), latest.data());
          }
        }
      }
    };
    if (threads == 1) {
      work(0);
    } else {
      std::vector<std::thread> pool;
      std::vector<std::exception_ptr> errs(static_cast<std::size_t>(threads));
      for (int t = 0; t < threads; ++t)
        pool.emplace_back([&, t] {
          try {
            work(t);
          } catch (...) {
            errs[static_cast<std::size_t>(t)] = std::current_exception();
          }
        });
      for (auto& th : pool) th.join();
      for (auto& e : errs)
        if (e) std::rethrow_exception(e);
    }
    for (std::size_t si = 0; si < scored.size(); ++si)
      for (int t = 0; t < threads; ++t) scored[si].baseline_ms += bl_ms[static_cast<std::size_t>(t)][si];
    for (std::size_t i = 0; i < count; ++i) {
      const std::uint8_t* m = b.dynamic_mask.data() + (i * static_cast<std::size_t>(frames) + obs) * cells;
      dyn_count.emplace_back(
          static_cast<std::size_t>(std::count_if(m, m + steps * cells, [](std::uint8_t x) { return x != 0; })),
          first + i);
    }
    if (o.progress) o.progress(first + count, n);
  }

  ReportInput in;
  in.spec = spec;
  in.data_file = o.data.string();
  in.split = o.split;
  in.provenance = o.provenance;
  in.report = o.config.report;
  in.config = {{"split", o.split},
               {"samples", n},
               {"baselines", o.baselines},
               {"metrics",
                {{"is_occupied", o.config.metrics.is_occupied},
                 {"is_free", o.config.metrics.is_free},
                 {"persistence_seen", o.config.metrics.persistence_seen},
                 {"persistence_min_cells", o.config.metrics.persistence_min_cells},
                 {"persistence_threshold", o.config.metrics.persistence_threshold},
                 {"persistence_fraction", o.config.metrics.persistence_fraction},
                 {"persistence_box_margin", o.config.metrics.persistence_box_margin},
                 {"moving_speed_vehicle", o.config.metrics.moving_speed_vehicle},
                 {"moving_speed_other", o.config.metrics.moving_speed_other}}},
               {"flow",
                {{"pyr_scale", o.config.flow.pyr_scale},
                 {"levels", o.config.flow.levels},
                 {"winsize", o.config.flow.winsize},
                 {"iterations", o.config.flow.iterations},
                 {"poly_n", o.config.flow.poly_n},
                 {"poly_sigma", o.config.flow.poly_sigma}}},
               {"threads", threads}};
  EvaluateResult res;
  res.samples = n;
  for (auto& s : scored) {
    ModelResult m;
    m.name = s.name;
    m.kind = s.kind;
    m.source = s.source;
    for (std::size_t t = 1; t < s.acc.size(); ++t) s.acc[0].merge(s.acc[t]);
    m.metrics = s.acc[0].summary();
    if (!s.sem.empty()) {
      for (std::size_t t = 1; t < s.sem.size(); ++t) s.sem[0].merge(s.sem[t]);
      m.semantic = s.sem[0].summary();
    }
    m.latency_ms = s.baseline >= 0 ? s.baseline_ms / static_cast<double>(n) : s.latency_ms;
    m.per_sample = std::move(s.per_sample);
    in.models.push_back(std::move(m));
  }
  // Qualitative cases, re-read and re-predicted (cheap: a handful of samples).
  std::stable_sort(dyn_count.begin(), dyn_count.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  const std::size_t ncases =
      std::min<std::size_t>(dyn_count.size(), static_cast<std::size_t>(std::max(0, o.config.report.qualitative_cases)));
  std::vector<std::size_t> picks;
  for (std::size_t k = 0; k < ncases; ++k) picks.push_back(dyn_count[k].second);
  for (const std::size_t idx : o.config.report.qualitative_samples) picks.push_back(idx);
  std::sort(picks.begin(), picks.end());
  picks.erase(std::unique(picks.begin(), picks.end()), picks.end());
  for (std::size_t idx : picks) {
    const io::SampleBatch b = data.read(split, idx, 1, io::kFieldEogm | io::kFieldEgoPose | io::kFieldAgents);
    QualitativeCase c;
    c.sample = static_cast<int>(idx);
    c.observed = obs;
    c.gt = b.eogm;
    for (auto& s : scored)
      c.pred.push_back(s.reader ? s.reader->eogm(idx)
                                : runBaseline(s.baseline, b.eogm.data(), obs, spec, steps, o.config, truthOf(b, 0)));
    in.cases.push_back(std::move(c));
  }
  res.report = writeReport(in, o.out);
  res.models = in.models;
  return res;
}

}  // namespace ogm::eval
