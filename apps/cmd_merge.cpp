// `ogmsim merge`: join the shards of `ogmsim generate --shard I/N` (pipeline/merge.hpp).
#include <signal.h>

#include <cstdio>

#include "apps/command.hpp"
#include "pipeline/merge.hpp"

namespace ogm::app {
namespace {

struct Args {
  std::vector<std::string> shards;
  std::string out;
  bool force = false;
};

const bool registered = registerCommand(
    {"merge", "Join dataset shards (generate --shard I/N) into the file one machine would have written", 31,
     [](CLI::App& sub) -> Runner {
       auto a = std::make_shared<Args>();
       sub.add_option("shards", a->shards, "Shard files, any order")->required();
       sub.add_option("--out", a->out, "Merged dataset FILE.h5 (appears only when complete)")->required();
       sub.add_flag("--force", a->force, "Overwrite an existing FILE.h5");
       return [a] {
         ::signal(SIGXFSZ, SIG_IGN);
         pipeline::MergeOptions o;
         for (const auto& s : a->shards) o.shards.emplace_back(s);
         o.out = a->out;
         o.force = a->force;
         const auto r = pipeline::mergeShards(o);
         std::printf("%s: %zu samples from %zu shards\n", r.out.c_str(), r.samples, r.shards);
         return 0;
       };
     }});

}  // namespace
}  // namespace ogm::app
