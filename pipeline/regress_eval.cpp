// The evaluate step of a regression case (see pipeline/regress_process.hpp).
#include <fstream>

#include "eval/evaluate_run.hpp"
#include "pipeline/provenance.hpp"
#include "pipeline/regress_process.hpp"

namespace ogm::pipeline::detail {

nlohmann::json evaluateCase(const std::filesystem::path& data, const std::filesystem::path& pred,
                            const std::string& source, const std::filesystem::path& out, int threads,
                            int qualitative_cases) {
  eval::EvaluateOptions eo;
  eo.data = data;
  eo.split = "test";
  eo.predictions.push_back({pred, "model", "model", source, -1});
  eo.out = out;
  eo.threads = threads;
  eo.provenance = provenance();
  eo.config.report.qualitative_cases = qualitative_cases;
  eval::evaluateRun(eo);
  std::ifstream in(out / "metrics.json");
  return nlohmann::json::parse(in);
}

}  // namespace ogm::pipeline::detail
