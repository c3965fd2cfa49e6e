#include "predictor/model/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>

#include "core/error.hpp"
#include "core/labels.hpp"
#include "io/atomic.hpp"
#include "io/dataset.hpp"
#include "io/hash.hpp"
#include "io/model_yaml.hpp"
#include "predictor/model/persist.hpp"
#include "predictor/model/version.hpp"

namespace ogm::model {
namespace fs = std::filesystem;

fs::path sibling(const fs::path& out, const std::string& suffix) {
  return out.parent_path() / (out.stem().string() + suffix);
}

namespace {

using Clock = std::chrono::steady_clock;

struct PhaseFiles {
  fs::path best, last, log;
};

/// Trainer state saved in `.last.h5` at every epoch end (so --resume is bit-identical:
/// weights and Adam moments as exact floats, the data-order RNG's full state).
struct PhaseState {
  int stage = 1;
  int epoch = 0;  ///< next epoch to run in `stage`
  double best_val = std::numeric_limits<double>::infinity();
  std::string rng;
  bool done = false;
  nlohmann::json to_json() const {
    return {{"stage", stage}, {"epoch", epoch}, {"best_val", best_val}, {"rng", rng}, {"done", done}};
  }
  static PhaseState from_json(const nlohmann::json& j) {
    PhaseState s;
    s.stage = j.at("stage").get<int>();
    s.epoch = j.at("epoch").get<int>();
    s.best_val = j.at("best_val").is_null() ? std::numeric_limits<double>::infinity() : j.at("best_val").get<double>();
    s.rng = j.at("rng").get<std::string>();
    s.done = j.at("done").get<bool>();
    return s;
  }
};

struct Context {
  const TrainOptions& o;
  io::DatasetReader& reader;
  std::string data_hash;
  int& budget;  // epochs left in this run (-1 = unlimited)
  int epochs_run = 0;
  std::vector<std::size_t> pool;  // training sequences to draw from (train.min_dynamic_cells); empty = all
  std::vector<float> class_w;     // the semantic phase's cross-entropy weights (train.class_weights)
  nlohmann::json class_weights;   // and their record, for its log
};

/// Calls fn(index of the batch's first sequence, batch) over the whole training split, read
/// in batches of 64 with only `fields`.
template <typename Fn>
void forEachTrainBatch(const io::DatasetReader& reader, unsigned fields, Fn&& fn) {
  const std::size_t n = reader.size(io::Split::kTrain), batch = 64;
  for (std::size_t first = 0; first < n; first += batch)
    fn(first, reader.read(io::Split::kTrain, first, std::min(batch, n - first), fields));
}

/// train.class_weights = median_frequency (Eigen & Fergus 2015): w_c = median_c' f_c' / f_c
/// with f_c the share of class c (the model's label variant, "unobserved" included) over
/// every cell of every training frame; 0 for a class that never occurs.
std::vector<float> medianFrequencyWeights(const io::DatasetReader& reader, const core::ModelConfig& cfg, int K,
                                          nlohmann::json& record) {
  const auto table = core::remapTable(core::variantFromName(cfg.label_variant));
  std::vector<std::uint64_t> count(static_cast<std::size_t>(K), 0);
  forEachTrainBatch(reader, io::kFieldSmgm, [&](std::size_t, const io::SampleBatch& b) {
    for (const std::uint8_t id : b.smgm) {
      const std::uint8_t c = table[id];
      if (c < K) ++count[c];
    }
  });
  std::uint64_t total = 0;
  for (auto c : count) total += c;
  std::vector<double> present;
  for (auto c : count)
    if (c > 0) present.push_back(static_cast<double>(c) / static_cast<double>(total));
  if (present.empty()) throw core::Error("train.class_weights: the training split has no SMGM cells");
  std::sort(present.begin(), present.end());
  const std::size_t m = present.size();
  const double median = m % 2 ? present[m / 2] : 0.5 * (present[m / 2 - 1] + present[m / 2]);
  std::vector<float> w(static_cast<std::size_t>(K), 0.0f);
  for (std::size_t c = 0; c < w.size(); ++c)
    if (count[c] > 0) w[c] = static_cast<float>(median * static_cast<double>(total) / static_cast<double>(count[c]));
  record = {{"method", "median_frequency"}, {"cells", count}, {"weights", w}};
  return w;
}

/// The training sequences whose predicted frames hold at least `min_cells` dynamic-mask
/// cells (train.min_dynamic_cells), in file order.
std::vector<std::size_t> dynamicPool(const io::DatasetReader& reader, const core::ModelConfig& cfg,
                                     const std::string& data_name) {
  std::vector<std::size_t> keep;
  forEachTrainBatch(reader, io::kFieldDynamicMask, [&](std::size_t first, const io::SampleBatch& b) {
    const std::size_t cells = b.cells(), T = static_cast<std::size_t>(b.frames);
    for (std::size_t i = 0; i < b.count; ++i) {
      const auto* m = b.dynamic_mask.data() + (i * T + static_cast<std::size_t>(cfg.extrap_start)) * cells;
      const auto count = std::count_if(m, m + (T - static_cast<std::size_t>(cfg.extrap_start)) * cells,
                                       [](std::uint8_t x) { return x != 0; });
      if (count >= cfg.train.min_dynamic_cells) keep.push_back(first + i);
    }
  });
  if (keep.empty())
    throw core::Error(data_name + ": no training sequence has train.min_dynamic_cells = " +
                      std::to_string(cfg.train.min_dynamic_cells) + " dynamic cells in its predicted frames");
  return keep;
}

void writeJsonAtomic(const fs::path& p, const nlohmann::json& j) { io::writeFileAtomic(p, j.dump(2) + "\n"); }

std::vector<std::size_t> drawEpoch(std::mt19937_64& rng, std::size_t n, std::size_t count) {
  std::vector<std::size_t> idx;
  std::vector<std::size_t> perm(n);
  while (idx.size() < count) {
    std::iota(perm.begin(), perm.end(), std::size_t{0});
    std::shuffle(perm.begin(), perm.end(), rng);
    idx.insert(idx.end(), perm.begin(), perm.end());
  }
  idx.resize(count);
  return idx;
}

/// The sections of a model configuration that `type` trains with: --resume compares
/// these only, so a change to another module's section of the same file (e.g. the
/// semantic stack sizes while PredNet trains) does not block resuming.
nlohmann::json trainedPart(nlohmann::json cfg, ModelType type) {
  if (type != ModelType::kOursMotion && type != ModelType::kPrednetMotion) cfg.erase("motion");
  switch (type) {
    case ModelType::kOursMotion:
    case ModelType::kPrednetMotion:
      cfg.erase("occupancy");
      cfg.erase("semantic");
      cfg.erase("double_prong");
      break;
    case ModelType::kSemantic:
      cfg.erase("occupancy");
      cfg.erase("double_prong");
      break;
    case ModelType::kPrednet:
      cfg.erase("semantic");
      cfg.erase("double_prong");
      break;
    case ModelType::kOurs:
      cfg.erase("double_prong");
      break;
    case ModelType::kDoubleProng:
      cfg.erase("occupancy");
      cfg.erase("semantic");
      break;
  }
  return cfg;
}

/// Train one module through both stages. Returns whether it finished (false when the
/// epoch budget of this run ran out).
bool trainPhase(Context& ctx, Model& model, const PhaseFiles& f, const std::string& phase, CheckpointMeta meta,
                const nlohmann::json& extra_header, double& best_out) {
  const auto& o = ctx.o;
  const auto& cfg = o.cfg;
  const std::string data_name = o.data.string();
  PhaseState st;
  nlohmann::json log = {
      {"model_type", modelTypeName(model.type())}, {"phase", phase}, {"epochs", nlohmann::json::array()}};
  std::mt19937_64 rng(cfg.train.seed);

  if (o.resume && fs::exists(f.last)) {
    LoadedModel lm = loadModel(f.last, model.type(), o.device, true);
    if (trainedPart(lm.header.at("config"), model.type()) != trainedPart(io::toJson(model.config()), model.type()))
      throw core::Error("--resume: " + f.last.string() + " was trained with a different configuration");
    if (lm.meta.train_data_hash != ctx.data_hash)
      throw core::Error("--resume: " + f.last.string() + " was trained on different data (hash " +
                        lm.meta.train_data_hash + ", " + data_name + " has " + ctx.data_hash + ")");
    if (!lm.header.contains("trainer")) throw core::Error("--resume: " + f.last.string() + " holds no trainer state");
    model = std::move(lm.model);
    st = PhaseState::from_json(lm.header.at("trainer"));
    std::istringstream in(st.rng);
    in >> rng;
    if (fs::exists(f.log)) {
      std::ifstream lf(f.log);
      try {
        log = nlohmann::json::parse(lf);
      } catch (const nlohmann::json::exception&) {
        // a damaged log restarts; training state is in .last.h5
      }
    }
  } else if (o.resume && phase != "semantic" && !fs::exists(f.last) && fs::exists(f.best)) {
    // nothing to resume for this phase: train it from the start
  }
  if (st.done) {
    best_out = st.best_val;
    return true;
  }
  if (model.type() == ModelType::kSemantic) model.setClassWeights(ctx.class_w);  // fresh or resumed

  const std::size_t n_train = ctx.reader.size(io::Split::kTrain);
  if (model.type() == ModelType::kSemantic && !ctx.class_weights.is_null()) log["class_weights"] = ctx.class_weights;
  if (!ctx.pool.empty())  // what train.min_dynamic_cells left to draw from
    log["train_sequences"] = {{"used", ctx.pool.size()}, {"of", n_train}};
  const std::size_t n_val_all = ctx.reader.size(io::Split::kVal);
  const std::size_t n_val = cfg.train.val_samples == 0
                                ? n_val_all
                                : std::min<std::size_t>(n_val_all, static_cast<std::size_t>(cfg.train.val_samples));
  const auto B = static_cast<std::size_t>(cfg.train.batch_size);
  const unsigned fields = datasetFields(model, true);
  const double res = ctx.reader.attributes().grid.resolution;

  // Validation batches, read once.
  std::vector<Batch> val;
  for (std::size_t i = 0; i < n_val; i += B) {
    const std::size_t c = std::min(B, n_val - i);
    std::vector<std::size_t> idx(c);
    std::iota(idx.begin(), idx.end(), i);
    val.push_back(toModelBatch(ctx.reader.read(io::Split::kVal, i, c, fields), model, "val", idx, data_name, res));
  }

  auto saveLast = [&](const nlohmann::json& training) {
    std::ostringstream r;
    r << rng;
    st.rng = r.str();
    CheckpointMeta m2 = meta;
    m2.training = training;
    nlohmann::json extra = extra_header;
    extra["trainer"] = st.to_json();
    saveModel(f.last, model, m2, true, extra);
  };

  while (true) {
    const core::TrainStageConfig& sc = st.stage == 1 ? cfg.train.stage1 : cfg.train.stage2;
    if (st.epoch >= sc.epochs) {
      if (st.stage == 1) {
        // Stage 2 starts from stage 1's best weights with a fresh optimizer (ref code's
        // extrapolation fine-tuning).
        if (cfg.train.stage1.epochs > 0 && fs::exists(f.best))
          model.loadParameters(io::readCheckpoint(f.best, false).params);
        model.resetOptimizer();
        st.stage = 2;
        st.epoch = 0;
        // a stage 2 of no epochs (the motion models' single stage) keeps stage 1's best
        if (cfg.train.stage2.epochs > 0) st.best_val = std::numeric_limits<double>::infinity();
        continue;
      }
      st.done = true;
      saveLast({{"phase", phase}, {"done", true}});
      best_out = st.best_val;
      return true;
    }
    if (ctx.budget == 0) return false;

    const Stage stage = st.stage == 1 ? Stage::kNextFrame : Stage::kRecursive;
    const double lr = st.epoch >= sc.lr_late_epoch ? sc.lr_late : sc.lr;
    model.setLearningRate(lr);
    auto idx =
        drawEpoch(rng, ctx.pool.empty() ? n_train : ctx.pool.size(), static_cast<std::size_t>(sc.samples_per_epoch));
    if (!ctx.pool.empty())
      for (auto& i : idx) i = ctx.pool[i];
    const auto t0 = Clock::now();
    double loss_sum = 0;
    std::size_t done = 0;
    for (std::size_t i = 0; i < idx.size(); i += B) {
      std::vector<std::size_t> bi(idx.begin() + static_cast<std::ptrdiff_t>(i),
                                  idx.begin() + static_cast<std::ptrdiff_t>(std::min(idx.size(), i + B)));
      Batch b = toModelBatch(ctx.reader.readIndices(io::Split::kTrain, bi, fields), model, "train", bi, data_name, res);
      loss_sum += model.trainStep(b, stage) * static_cast<double>(bi.size());
      done += bi.size();
      if (o.progress) {
        TrainProgress p;
        p.phase = phase;
        p.stage = st.stage;
        p.epoch = st.epoch;
        p.epochs = sc.epochs;
        p.done = done;
        p.total = idx.size();
        p.loss = loss_sum / static_cast<double>(done);
        p.seq_per_s =
            static_cast<double>(done) / std::max(1e-9, std::chrono::duration<double>(Clock::now() - t0).count());
        o.progress(p);
      }
    }
    const double secs = std::chrono::duration<double>(Clock::now() - t0).count();
    double val_sum = 0;
    std::size_t val_n = 0;
    for (const auto& vb : val) {
      val_sum += model.loss(vb, stage) * vb.n;
      val_n += static_cast<std::size_t>(vb.n);
    }
    const double val_loss = val_n ? val_sum / static_cast<double>(val_n) : loss_sum / static_cast<double>(done);
    const bool best = val_loss < st.best_val;
    const nlohmann::json training = {{"phase", phase},
                                     {"stage", st.stage},
                                     {"epoch", st.epoch},
                                     {"val_loss", val_loss},
                                     {"train_loss", loss_sum / static_cast<double>(done)},
                                     {"threads", o.threads},
                                     {"device", o.device}};
    st.epoch += 1;
    if (best) {
      st.best_val = val_loss;
      CheckpointMeta m2 = meta;
      m2.training = training;
      saveModel(f.best, model, m2, true, extra_header);
    }
    saveLast(training);
    log["epochs"].push_back({{"stage", st.stage},
                             {"epoch", st.epoch - 1},
                             {"lr", lr},
                             {"train_loss", loss_sum / static_cast<double>(done)},
                             {"val_loss", val_loss},
                             {"best", best},
                             {"sequences", done},
                             {"seconds", secs},
                             {"seq_per_s", static_cast<double>(done) / std::max(1e-9, secs)}});
    writeJsonAtomic(f.log, log);
    ++ctx.epochs_run;
    if (ctx.budget > 0) --ctx.budget;
    if (o.progress) {
      TrainProgress p;
      p.phase = phase;
      p.stage = st.stage;
      p.epoch = st.epoch - 1;
      p.epochs = sc.epochs;
      p.done = p.total = done;
      p.loss = loss_sum / static_cast<double>(done);
      p.seq_per_s = static_cast<double>(done) / std::max(1e-9, secs);
      p.epoch_end = true;
      p.val_loss = val_loss;
      p.best = best;
      o.progress(p);
    }
  }
}

}  // namespace

TrainResult train(const TrainOptions& o) {
  io::validateModelConfig(o.cfg, "model config");
  setThreads(o.threads);
  const std::string data_name = o.data.string();
  io::DatasetReader reader(o.data);
  const auto& attrs = reader.attributes();
  for (io::Split s : {io::Split::kTrain, io::Split::kVal})
    if (reader.size(s) == 0)
      throw core::Error(data_name + ": split '" + std::string(io::splitName(s)) +
                        "' is missing or empty (training needs 'train' and 'val')");
  if (attrs.sequence_length != o.cfg.frames)
    throw core::Error(data_name + ": sequences have " + std::to_string(attrs.sequence_length) +
                      " frames, the model config expects " + std::to_string(o.cfg.frames));
  if (o.out.has_parent_path() && !fs::is_directory(o.out.parent_path()))
    throw core::Error(o.out.string() + ": output folder '" + o.out.parent_path().string() + "' does not exist");

  const int K = core::numClasses(core::variantFromName(o.cfg.label_variant));
  CheckpointMeta meta;
  meta.grid = attrs.grid;
  meta.train_data_hash = io::datasetContentHash(o.data);
  meta.train_data_file = fs::absolute(o.data).string();
  meta.provenance = o.provenance;

  int budget = o.max_epochs;
  Context ctx{o, reader, meta.train_data_hash, budget, 0, {}, {}, {}};
  if (o.cfg.train.min_dynamic_cells > 0) ctx.pool = dynamicPool(reader, o.cfg, data_name);
  TrainResult res;
  res.checkpoint = o.out;

  auto files = [&](const std::string& infix) {
    return PhaseFiles{sibling(o.out, infix + ".h5"), sibling(o.out, infix + ".last.h5"),
                      sibling(o.out, infix + ".log.json")};
  };
  auto finish = [&](bool finished, double best) {
    res.finished = finished;
    res.best_val_loss = best;
    res.epochs_run = ctx.epochs_run;
    return res;
  };

  Model model(o.type, o.cfg, K, o.device);
  checkCompatible(model, meta, attrs, o.out.string(), data_name);
  double best = 0;
  // A semantic module trained in this run gets the configured cross-entropy weights.
  const bool trains_semantic =
      o.type == ModelType::kSemantic || (o.type == ModelType::kOurs && o.semantic_ckpt.empty() && o.init_ckpt.empty());
  if (trains_semantic && o.cfg.train.class_weights == "median_frequency")
    ctx.class_w = medianFrequencyWeights(reader, o.cfg, K, ctx.class_weights);

  // --init (fine-tuning): the trained weights replace the seeded initialisation; the
  // optimizer stays fresh. A resumed run ignores it (its .last.h5 holds newer weights).
  nlohmann::json init_info;
  if (!o.init_ckpt.empty()) {
    LoadedModel lm = loadModel(o.init_ckpt, o.type, o.device);
    checkCompatible(lm.model, lm.meta, attrs, o.init_ckpt.string(), data_name);
    try {
      model.loadParameters(lm.model.parameters());
    } catch (const core::Error& e) {
      throw core::Error("--init " + o.init_ckpt.string() + ": " + e.what());
    }
    init_info = {{"file", fs::absolute(o.init_ckpt).string()}, {"hash", io::sha256File(o.init_ckpt)}};
  }
  const nlohmann::json init_header =
      init_info.is_null() ? nlohmann::json::object() : nlohmann::json{{"init", init_info}};

  if (o.type == ModelType::kOurs) {
    nlohmann::json sem_info;
    if (o.semantic_ckpt.empty() && !init_info.is_null()) {
      // fine-tuning ours: the semantic module came with --init's weights and stays frozen
      sem_info = init_info;
      sem_info["module_of"] = "init";  // the file is an ours checkpoint
    } else {
      Model sem(ModelType::kSemantic, o.cfg, K, o.device);
      if (!o.semantic_ckpt.empty()) {
        LoadedModel lm = loadModel(o.semantic_ckpt, ModelType::kSemantic, o.device);
        if (lm.model.config().label_variant != o.cfg.label_variant)
          throw core::Error(o.semantic_ckpt.string() + ": semantic module uses label variant '" +
                            lm.model.config().label_variant + "', the config '" + o.cfg.label_variant + "'");
        checkCompatible(lm.model, lm.meta, attrs, o.semantic_ckpt.string(), data_name);
        sem = std::move(lm.model);
        sem_info = {{"file", fs::absolute(o.semantic_ckpt).string()}, {"hash", io::sha256File(o.semantic_ckpt)}};
      } else {
        const PhaseFiles sf = files(".semantic");
        double sbest = 0;
        if (!trainPhase(ctx, sem, sf, "semantic", meta, {}, sbest)) return finish(false, sbest);
        sem = std::move(loadModel(sf.best, ModelType::kSemantic, o.device).model);
        sem_info = {{"file", fs::absolute(sf.best).string()}, {"hash", io::sha256File(sf.best)}};
      }
      model.setSemanticModule(sem);
    }
    nlohmann::json h = init_header;
    h["semantic_module"] = sem_info;
    const PhaseFiles of{o.out, sibling(o.out, ".last.h5"), sibling(o.out, ".log.json")};
    const bool fin = trainPhase(ctx, model, of, "ours", meta, h, best);
    return finish(fin, best);
  }
  const PhaseFiles pf{o.out, sibling(o.out, ".last.h5"), sibling(o.out, ".log.json")};
  const bool fin = trainPhase(ctx, model, pf, modelTypeName(o.type), meta, init_header, best);
  return finish(fin, best);
}

}  // namespace ogm::model
