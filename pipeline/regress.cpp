// The regression-suite parent: validation, one process per case, JUnit and the report.
#include "pipeline/regress.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "core/error.hpp"
#include "eval/report.hpp"
#include "io/atomic.hpp"
#include "io/scenario_yaml.hpp"
#include "io/suite_yaml.hpp"
#include "pipeline/provenance.hpp"
#include "pipeline/regress_process.hpp"

namespace ogm::pipeline {
namespace fs = std::filesystem;
using core::CheckType;
using nlohmann::json;

namespace {

using eval::htmlEscape;

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string fmt(double v) {
  if (!std::isfinite(v)) return "-";
  char b[48];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

fs::path modelPath(const core::SuiteConfig& s, const core::CaseConfig& c, const std::map<std::string, fs::path>& over) {
  if (auto it = over.find(c.model); it != over.end()) return it->second;
  if (auto it = s.models.find(c.model); it != s.models.end()) return it->second;
  return c.model;
}

std::string indexHtml(const core::SuiteConfig& suite, const RegressResult& r) {
  std::ostringstream o;
  o << "<!doctype html><html><head><meta charset=\"utf-8\"><title>ogmsim regress: " << htmlEscape(suite.name)
    << "</title><style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}td,th{border:1px solid "
       "#ccc;padding:3px 8px;font-size:13px}.pass{color:#070}.fail{color:#b00;font-weight:bold}img{max-width:420px;"
       "margin:4px;border:1px solid #999}</style></head><body>\n";
  o << "<h1>Regression suite " << htmlEscape(suite.name) << "</h1>\n<p>" << htmlEscape(suite.description) << "</p>\n";
  o << "<p>" << r.cases.size() << " cases, " << r.checks << " checks, <span class=\"" << (r.passed() ? "pass" : "fail")
    << "\">" << r.failures << " failed</span>, " << fmt(r.seconds) << " s. JUnit: <a href=\"junit.xml\">junit.xml</a>, "
    << "summary: <a href=\"summary.json\">summary.json</a>.</p>\n";
  for (const auto& c : r.cases) {
    o << "<h2 id=\"" << htmlEscape(c.name) << "\">" << htmlEscape(c.name) << " <span class=\""
      << (c.passed() ? "pass\">passed" : "fail\">FAILED") << "</span></h2>\n";
    o << "<p>seed " << c.seed << ", " << fmt(c.seconds) << " s; <a href=\"cases/" << htmlEscape(c.name)
      << "/log.txt\">log</a>, <a href=\"cases/" << htmlEscape(c.name) << "/result.json\">result.json</a>";
    if (c.stats.contains("report"))
      o << ", <a href=\"cases/" << htmlEscape(c.name) << "/report/index.html\">evaluation report</a>";
    o << "</p>\n";
    if (c.crashed) o << "<pre class=\"fail\">" << htmlEscape(c.crash_message) << "</pre>\n";
    if (!c.checks.empty()) {
      o << "<table><tr><th>check</th><th>type</th><th>result</th><th>value</th><th>bound</th><th>message</th></tr>\n";
      for (const auto& k : c.checks) {
        o << "<tr><td>" << htmlEscape(k.name) << "</td><td>" << htmlEscape(k.type) << "</td><td class=\""
          << (k.pass ? "pass\">pass" : (k.error ? "fail\">error" : "fail\">FAIL")) << "</td><td>" << fmt(k.value)
          << "</td><td>" << htmlEscape(k.bound) << "</td><td>" << htmlEscape(k.message) << "</td></tr>\n";
      }
      o << "</table>\n";
    }
    for (const auto& k : c.checks)
      for (const auto& a : k.artifacts)
        if (a.size() > 4 && a.substr(a.size() - 4) == ".png")
          o << "<img src=\"cases/" << htmlEscape(c.name) << "/" << htmlEscape(a) << "\" title=\"" << htmlEscape(a)
            << "\">";
    if (c.stats.contains("report")) {
      // The evaluate report's qualitative figures: predicted vs. ground truth.
      const fs::path rep = r.index.parent_path() / "cases" / c.name / "report";
      std::error_code ec;
      std::vector<std::string> imgs;
      if (fs::is_directory(rep, ec))
        for (const auto& e : fs::recursive_directory_iterator(rep, ec))
          if (e.path().extension() == ".png" && e.path().filename().string().find("qualitative") != std::string::npos)
            imgs.push_back(fs::relative(e.path(), r.index.parent_path()).string());
      std::sort(imgs.begin(), imgs.end());
      for (const auto& i : imgs) o << "<img src=\"" << htmlEscape(i) << "\" title=\"" << htmlEscape(i) << "\">";
    }
    o << "\n";
  }
  o << "<h2>Provenance</h2><pre>" << htmlEscape(provenance().dump(2)) << "</pre></body></html>\n";
  return o.str();
}

}  // namespace

std::vector<std::string> validateSuite(const core::SuiteConfig& suite, bool update_golden,
                                       const std::map<std::string, fs::path>& models) {
  std::vector<std::string> problems;
  std::error_code ec;
  for (const auto& c : suite.cases) {
    if (!c.error.empty()) {
      problems.push_back(c.name + ": " + c.error);
      continue;
    }
    try {
      if (!c.scenario.empty()) io::checkScenarioSettings(io::loadScenario(c.scenario));
    } catch (const std::exception& e) {
      problems.push_back(c.name + ": scenario: " + e.what());
    }
    const bool pred = std::any_of(c.checks.begin(), c.checks.end(), [](const auto& k) {
      return k.type == CheckType::kMetric || k.type == CheckType::kObjectPersistence;
    });
    if (pred) {
      const fs::path m = modelPath(suite, c, models);
      if (!fs::is_regular_file(m, ec))
        problems.push_back(c.name + ": model '" + c.model + "': checkpoint " + m.string() + " is missing");
    }
    for (const auto& f : c.faults) {
      try {
        io::parseFault(io::faultToString(f));
      } catch (const std::exception& e) {
        problems.push_back(c.name + ": " + e.what());
      }
    }
    for (const auto& k : c.checks) {
      if (k.type == CheckType::kGoldenRender && !fs::is_regular_file(k.input, ec))
        problems.push_back(c.name + ": check '" + k.name + "': input grid " + k.input.string() + " is missing");
      if ((k.type == CheckType::kGoldenGrid || k.type == CheckType::kGoldenRender) && !update_golden &&
          !fs::is_regular_file(k.file, ec))
        problems.push_back(c.name + ": check '" + k.name + "': golden file " + k.file.string() +
                           " is missing (make it with ogmsim regress --update-golden)");
    }
  }
  return problems;
}

RegressResult runRegress(const RegressOptions& o) {
  const auto t0 = Clock::now();
  const core::SuiteConfig suite = io::loadSuite(o.suite);
  std::vector<const core::CaseConfig*> selected;
  for (const auto& n : o.cases) {
    const auto it = std::find_if(suite.cases.begin(), suite.cases.end(), [&](const auto& c) { return c.name == n; });
    if (it == suite.cases.end()) {
      std::string names;
      for (const auto& c : suite.cases) names += (names.empty() ? "" : ", ") + c.name;
      throw core::Error(suite.file.string() + ": no case named '" + n + "' (cases: " + names + ")");
    }
    selected.push_back(&*it);
  }
  if (o.cases.empty())
    for (const auto& c : suite.cases) selected.push_back(&c);
  if (o.jobs < 1) throw core::Error("regress: --jobs must be >= 1, got " + std::to_string(o.jobs));
  for (const auto& f : o.faults) io::parseFault(io::faultToString(f));  // throws for unknown faults

  fs::create_directories(o.out);
  io::ensureWritableDir(o.out);
  const fs::path cases_dir = o.out / "cases";
  fs::create_directories(cases_dir);
  const fs::path bin = o.binary.empty() ? detail::selfExe() : o.binary;

  struct Running {
    std::size_t index;
    pid_t pid;
    Clock::time_point start;
  };
  std::vector<CaseResult> results(selected.size());
  std::deque<std::size_t> queue;
  for (std::size_t i = 0; i < selected.size(); ++i) queue.push_back(i);
  std::vector<Running> running;

  auto launch = [&](std::size_t i) {
    const core::CaseConfig& c = *selected[i];
    const fs::path dir = cases_dir / c.name;
    std::error_code ec;
    fs::remove_all(dir, ec);
    fs::create_directories(dir);
    std::vector<std::string> a = {
        bin.string(), "regress", suite.file.string(), "--case",    c.name,
        "--worker",   "--out",   dir.string(),        "--threads", std::to_string(std::max(1, o.threads))};
    if (o.update_golden) a.push_back("--update-golden");
    if (o.seed_offset) {
      a.push_back("--seed-offset");
      a.push_back(std::to_string(*o.seed_offset));
    }
    for (const auto& f : o.faults) {
      a.push_back("--inject-fault");
      a.push_back(io::faultToString(f));
    }
    for (const auto& [name, path] : o.models) {
      a.push_back("--model");
      a.push_back(name + "=" + path.string());
    }
    if (!o.sim_cache.empty()) {
      a.push_back("--sim-cache");
      a.push_back(fs::absolute(o.sim_cache).string());
    }
    if (o.log) o.log("case " + c.name + ": started");
    running.push_back({i, detail::spawn(a, dir / "log.txt"), Clock::now()});
  };

  auto collect = [&](const Running& r, const detail::ExitInfo& ex) {
    const core::CaseConfig& c = *selected[r.index];
    const fs::path dir = cases_dir / c.name;
    CaseResult res;
    bool have = false;
    std::error_code ec;
    if (ex.exited && ex.code == 0 && fs::is_regular_file(dir / "result.json", ec)) {
      try {
        std::ifstream in(dir / "result.json");
        res = CaseResult::fromJson(json::parse(in));
        have = true;
      } catch (const std::exception&) {
      }
    }
    if (!have) {
      res = CaseResult{};
      res.name = c.name;
      res.crashed = true;
      res.seed = c.seed.value_or(0);
      res.crash_message = "case '" + c.name + "' process " + ex.describe() +
                          (ex.timed_out ? " after " + std::to_string(c.timeout_s) + " s" : "") + "; log " +
                          (dir / "log.txt").string() + ":\n" + detail::tail(dir / "log.txt", 3000);
    }
    res.seconds = secondsSince(r.start);
    if (o.log) {
      int failed = 0;
      for (const auto& k : res.checks) failed += !k.pass;
      o.log("case " + c.name + ": " + (res.passed() ? "passed" : "FAILED") + " (" + std::to_string(res.checks.size()) +
            " checks, " + std::to_string(failed) + " failed" + (res.crashed ? ", crashed" : "") + ", " +
            fmt(res.seconds) + " s)");
      for (const auto& k : res.checks)
        if (!k.pass || (o.update_golden && (k.type == "golden_grid" || k.type == "golden_render")))
          o.log("  " + k.message);
      if (res.crashed) o.log("  " + res.crash_message.substr(0, res.crash_message.find('\n')));
    }
    results[r.index] = std::move(res);
  };

  while (!queue.empty() || !running.empty()) {
    while (!queue.empty() && static_cast<int>(running.size()) < o.jobs) {
      launch(queue.front());
      queue.pop_front();
    }
    bool progressed = false;
    for (std::size_t j = 0; j < running.size();) {
      int status = 0;
      const Running r = running[j];
      const pid_t w = ::waitpid(r.pid, &status, WNOHANG);
      detail::ExitInfo ex;
      bool done = false;
      if (w == r.pid) {
        done = true;
        if (WIFEXITED(status)) {
          ex.exited = true;
          ex.code = WEXITSTATUS(status);
        } else if (WIFSIGNALED(status)) {
          ex.signal = WTERMSIG(status);
        }
      } else if (w < 0) {
        done = true;
      } else if (secondsSince(r.start) > selected[r.index]->timeout_s) {
        ::kill(-r.pid, SIGKILL);
        ::waitpid(r.pid, &status, 0);
        ex.timed_out = true;
        done = true;
      }
      if (done) {
        collect(r, ex);
        running.erase(running.begin() + static_cast<std::ptrdiff_t>(j));
        progressed = true;
      } else {
        ++j;
      }
    }
    if (!progressed) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }

  RegressResult out;
  out.cases = std::move(results);
  for (const auto& c : out.cases) {
    if (c.crashed) {
      ++out.checks;
      ++out.failures;
    }
    for (const auto& k : c.checks) {
      ++out.checks;
      out.failures += !k.pass;
    }
  }
  out.seconds = secondsSince(t0);
  out.junit = o.junit.empty() ? o.out / "junit.xml" : o.junit;
  out.summary = o.out / "summary.json";
  out.index = o.out / "index.html";
  if (!out.junit.parent_path().empty()) fs::create_directories(out.junit.parent_path());
  io::writeFileAtomic(out.junit, junitXml(suite.name, out.cases, provenance()));
  json s;
  s["suite"] = io::suiteToJson(suite);
  s["passed"] = out.passed();
  s["checks"] = out.checks;
  s["failures"] = out.failures;
  s["seconds"] = out.seconds;
  s["jobs"] = o.jobs;
  s["seed_offset"] = o.seed_offset ? json(*o.seed_offset) : json(nullptr);
  json faults = json::array();
  for (const auto& f : o.faults) faults.push_back(io::faultToString(f));
  s["faults"] = faults;
  json cs = json::array();
  for (const auto& c : out.cases) cs.push_back(c.toJson());
  s["cases"] = cs;
  s["provenance"] = provenance();
  io::writeFileAtomic(out.summary, s.dump(2) + "\n");
  io::writeFileAtomic(o.out / "summary.md", summaryText(out) + "\n");
  io::writeFileAtomic(out.index, indexHtml(suite, out));
  return out;
}

std::string summaryText(const RegressResult& r) {
  std::ostringstream o;
  int passed = 0;
  for (const auto& c : r.cases) passed += c.passed();
  o << "regress: " << passed << "/" << r.cases.size() << " cases passed, " << (r.checks - r.failures) << "/" << r.checks
    << " checks passed in " << fmt(r.seconds) << " s";
  for (const auto& c : r.cases) {
    if (c.passed()) continue;
    o << "\n  FAILED " << c.name;
    if (c.crashed) o << ": " << c.crash_message.substr(0, c.crash_message.find('\n'));
    for (const auto& k : c.checks)
      if (!k.pass) o << "\n    " << k.message;
  }
  return o.str();
}

}  // namespace ogm::pipeline
