#include "pipeline/merge.hpp"

#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.hpp"
#include "io/atomic.hpp"
#include "io/dataset.hpp"
#include "pipeline/generate.hpp"

namespace ogm::pipeline {
namespace fs = std::filesystem;

namespace {

struct Shard {
  fs::path path;
  std::unique_ptr<io::DatasetReader> reader;
  int index = 0, count = 0;
};

// The first attribute in which two shards' settings differ ("" if none). Provenance
// (the build that made each shard) and the shard attribute itself may differ.
std::string differingAttribute(const io::DatasetAttributes& a, const io::DatasetAttributes& b) {
  if (a.grid != b.grid) return "grid (" + a.grid.str() + " vs " + b.grid.str() + ")";
  if (a.max_agents != b.max_agents) return "max_agents";
  if (a.sequence_length != b.sequence_length) return "sequence_length";
  if (a.sensor_preset != b.sensor_preset) return "sensor_preset (" + a.sensor_preset + " vs " + b.sensor_preset + ")";
  if (a.sensor_config != b.sensor_config) return "sensor_config";
  if (a.grid_config != b.grid_config) return "grid_config";
  if (a.label_map != b.label_map) return "label_map";
  if (a.scenario_hashes != b.scenario_hashes) return "scenario_hashes (scenario files changed between shards)";
  if (a.generation != b.generation) return "generation (scenarios, --sequences, --seed, --stride or other flags)";
  auto ea = a.extra, eb = b.extra;
  ea.erase("shard");
  eb.erase("shard");
  if (ea != eb) return "extra attributes";
  return "";
}

}  // namespace

MergeResult mergeShards(const MergeOptions& o) {
  if (o.shards.empty()) throw core::Error("merge: no shard files given");
  if (o.out.empty()) throw core::Error("merge: --out is required");
  std::error_code ec;
  io::AtomicPath final_path(o.out);
  if (fs::exists(o.out, ec) && !o.force) throw core::Error(o.out.string() + ": exists; pass --force to overwrite it");
  for (const auto& p : o.shards) {
    if (fs::exists(p, ec) && fs::exists(o.out, ec) && fs::equivalent(p, o.out, ec)) {
      throw core::Error(o.out.string() + ": is also one of the shards to merge");
    }
  }

  std::vector<Shard> shards;
  for (const auto& p : o.shards) {
    Shard s;
    s.path = p;
    s.reader = std::make_unique<io::DatasetReader>(p);  // clear error for missing/corrupt/foreign files
    const auto& ex = s.reader->attributes().extra;
    const auto it = ex.find("shard");
    if (it == ex.end()) {
      throw core::Error(p.string() + ": not a shard (made without --shard I/N); nothing to merge it with");
    }
    try {
      const auto j = nlohmann::json::parse(it->second);
      s.index = j.at("index").get<int>();
      s.count = j.at("count").get<int>();
    } catch (const std::exception&) {
      throw core::Error(p.string() + ": malformed 'shard' attribute '" + it->second + "'");
    }
    shards.push_back(std::move(s));
  }

  const io::DatasetAttributes& ref = shards[0].reader->attributes();
  const int n = shards[0].count;
  std::map<int, std::size_t> by_index;
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const Shard& s = shards[i];
    if (s.count != n) {
      throw core::Error(s.path.string() + ": is shard " + std::to_string(s.index) + "/" + std::to_string(s.count) +
                        ", but " + shards[0].path.string() + " is one of " + std::to_string(n));
    }
    const std::string diff = differingAttribute(ref, s.reader->attributes());
    if (!diff.empty()) {
      throw core::Error(s.path.string() + ": made with different settings than " + shards[0].path.string() + " (" +
                        diff + " differs)");
    }
    if (!by_index.emplace(s.index, i).second) {
      throw core::Error(s.path.string() + ": shard " + std::to_string(s.index) + "/" + std::to_string(n) +
                        " given twice (also " + shards[by_index[s.index]].path.string() + ")");
    }
  }
  if (static_cast<int>(by_index.size()) != n) {
    std::string missing;
    for (int i = 0; i < n; ++i) {
      if (!by_index.count(i)) missing += (missing.empty() ? "" : ", ") + std::to_string(i);
    }
    throw core::Error("merge: shards " + missing + " of " + std::to_string(n) + " are missing");
  }

  RunPlan plan;
  try {
    plan = RunPlan::fromJson(nlohmann::json::parse(ref.generation).at("plan"));
  } catch (const nlohmann::json::exception& e) {
    throw core::Error(shards[0].path.string() + ": no run plan in its 'generation' attribute (" + e.what() + ")");
  }
  // Each shard must hold exactly its runs' windows.
  for (const auto& [index, i] : by_index) {
    std::array<std::size_t, 3> expect{};
    for (int slot : plan.shardSlots(index, n)) {
      const auto& r = plan.runs[static_cast<std::size_t>(slot)];
      expect[static_cast<int>(r.split)] += r.window_starts.size();
    }
    for (io::Split sp : io::kAllSplits) {
      const std::size_t have = shards[i].reader->size(sp);
      if (have != expect[static_cast<int>(sp)]) {
        throw core::Error(shards[i].path.string() + ": holds " + std::to_string(have) + " " +
                          std::string(io::splitName(sp)) + " samples, its runs of the plan make " +
                          std::to_string(expect[static_cast<int>(sp)]) + " (incomplete or damaged shard)");
      }
    }
  }

  io::DatasetAttributes attrs = ref;
  attrs.extra.erase("shard");
  try {
    auto prov = nlohmann::json::parse(ref.provenance);
    prov["merged_shards"] = n;
    attrs.provenance = prov.dump();
  } catch (const std::exception&) {
  }
  std::uintmax_t bytes = 1 << 20;
  for (const auto& s : shards) bytes += fs::file_size(s.path, ec);
  requireFreeSpace(o.out, bytes);
  MergeResult res;
  res.out = o.out;
  res.shards = shards.size();
  {
    io::DatasetWriter w(final_path.tmp(), attrs, shards[0].reader->deflate());
    std::vector<std::array<std::size_t, 3>> cursor(static_cast<std::size_t>(n));
    for (io::Split sp : io::kAllSplits) {
      for (const auto& r : plan.runs) {
        if (r.split != sp) continue;
        const int idx = r.slot % n;
        const Shard& s = shards[by_index[idx]];
        auto& c = cursor[static_cast<std::size_t>(idx)][static_cast<int>(sp)];
        w.copyFrom(*s.reader, sp, c, r.window_starts.size(), sp);
        c += r.window_starts.size();
      }
      res.samples += w.size(sp);
    }
    w.close();
  }
  final_path.commit();
  return res;
}

}  // namespace ogm::pipeline
