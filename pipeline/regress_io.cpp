// Regression results as JSON and JUnit XML; float grids as NumPy .npy files.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "io/atomic.hpp"
#include "pipeline/regress.hpp"

namespace ogm::pipeline {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
double numOr(const json& j, const char* key) {
  const auto it = j.find(key);
  return it == j.end() || it->is_null() ? std::numeric_limits<double>::quiet_NaN() : it->get<double>();
}

std::string xmlEscape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (unsigned char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      case '\'':
        o += "&apos;";
        break;
      case '\n':
        o += "&#10;";
        break;
      case '\t':
        o += "&#9;";
        break;
      case '\r':
        break;
      default:
        if (c < 0x20) continue;  // not allowed in XML 1.0
        o += static_cast<char>(c);
    }
  }
  return o;
}

std::string fmtSeconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", s);
  return b;
}

/// Flatten a JSON object into "a.b.c" = value properties.
void flatten(const json& j, const std::string& prefix, std::vector<std::pair<std::string, std::string>>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
  } else if (j.is_string()) {
    out.emplace_back(prefix, j.get<std::string>());
  } else {
    out.emplace_back(prefix, j.dump());
  }
}

}  // namespace

json CheckResult::toJson() const {
  json j;
  j["name"] = name;
  j["type"] = type;
  j["pass"] = pass;
  j["error"] = error;
  j["value"] = num(value);
  j["bound"] = bound;
  j["limit"] = num(limit);
  j["reference"] = num(reference);
  j["message"] = message;
  j["seconds"] = seconds;
  j["artifacts"] = artifacts;
  return j;
}

CheckResult CheckResult::fromJson(const json& j) {
  CheckResult c;
  c.name = j.value("name", "");
  c.type = j.value("type", "");
  c.pass = j.value("pass", false);
  c.error = j.value("error", false);
  c.value = numOr(j, "value");
  c.bound = j.value("bound", "");
  c.limit = numOr(j, "limit");
  c.reference = numOr(j, "reference");
  c.message = j.value("message", "");
  c.seconds = j.value("seconds", 0.0);
  if (j.contains("artifacts")) c.artifacts = j["artifacts"].get<std::vector<std::string>>();
  return c;
}

bool CaseResult::passed() const {
  if (crashed) return false;
  for (const auto& c : checks)
    if (!c.pass) return false;
  return !checks.empty();
}

json CaseResult::toJson() const {
  json j;
  j["name"] = name;
  j["crashed"] = crashed;
  j["crash_message"] = crash_message;
  j["seconds"] = seconds;
  j["seed"] = seed;
  j["passed"] = passed();
  json cs = json::array();
  for (const auto& c : checks) cs.push_back(c.toJson());
  j["checks"] = cs;
  j["provenance"] = provenance;
  j["stats"] = stats;
  return j;
}

CaseResult CaseResult::fromJson(const json& j) {
  CaseResult r;
  r.name = j.value("name", "");
  r.crashed = j.value("crashed", false);
  r.crash_message = j.value("crash_message", "");
  r.seconds = j.value("seconds", 0.0);
  r.seed = j.value("seed", std::uint64_t{0});
  for (const auto& c : j.value("checks", json::array())) r.checks.push_back(CheckResult::fromJson(c));
  r.provenance = j.value("provenance", json::object());
  r.stats = j.value("stats", json::object());
  return r;
}

std::string junitXml(const std::string& suite_name, const std::vector<CaseResult>& cases, const json& provenance) {
  int tests = 0, failures = 0, errors = 0;
  double time = 0;
  for (const auto& c : cases) {
    time += c.seconds;
    if (c.crashed) {
      ++tests;
      ++errors;
    }
    for (const auto& k : c.checks) {
      ++tests;
      if (!k.pass) ++(k.error ? errors : failures);
    }
  }
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  o << "<testsuites name=\"" << xmlEscape(suite_name) << "\" tests=\"" << tests << "\" failures=\"" << failures
    << "\" errors=\"" << errors << "\" time=\"" << fmtSeconds(time) << "\">\n";
  std::vector<std::pair<std::string, std::string>> prov;
  flatten(provenance, "provenance", prov);
  for (const auto& c : cases) {
    int t = 0, f = 0, e = 0;
    if (c.crashed) {
      ++t;
      ++e;
    }
    for (const auto& k : c.checks) {
      ++t;
      if (!k.pass) ++(k.error ? e : f);
    }
    o << "  <testsuite name=\"" << xmlEscape(suite_name + "." + c.name) << "\" tests=\"" << t << "\" failures=\"" << f
      << "\" errors=\"" << e << "\" time=\"" << fmtSeconds(c.seconds) << "\">\n";
    o << "    <properties>\n";
    o << "      <property name=\"case\" value=\"" << xmlEscape(c.name) << "\"/>\n";
    o << "      <property name=\"seed\" value=\"" << c.seed << "\"/>\n";
    std::vector<std::pair<std::string, std::string>> props = prov;
    if (!c.provenance.empty()) {
      props.clear();
      flatten(c.provenance, "provenance", props);
    }
    for (const auto& [k, v] : props)
      o << "      <property name=\"" << xmlEscape(k) << "\" value=\"" << xmlEscape(v) << "\"/>\n";
    o << "    </properties>\n";
    const std::string cls = xmlEscape(suite_name + "." + c.name);
    if (c.crashed) {
      o << "    <testcase classname=\"" << cls << "\" name=\"case\" time=\"" << fmtSeconds(c.seconds) << "\">\n";
      const auto nl = c.crash_message.find('\n');
      o << "      <error message=\"" << xmlEscape(c.crash_message.substr(0, nl)) << "\" type=\"crash\">"
        << xmlEscape(c.crash_message) << "</error>\n";
      o << "    </testcase>\n";
    }
    for (const auto& k : c.checks) {
      o << "    <testcase classname=\"" << cls << "\" name=\"" << xmlEscape(k.name) << "\" time=\""
        << fmtSeconds(k.seconds) << "\">\n";
      o << "      <properties>\n";
      o << "        <property name=\"type\" value=\"" << xmlEscape(k.type) << "\"/>\n";
      if (std::isfinite(k.value)) o << "        <property name=\"value\" value=\"" << k.value << "\"/>\n";
      if (!k.bound.empty()) o << "        <property name=\"bound\" value=\"" << xmlEscape(k.bound) << "\"/>\n";
      if (std::isfinite(k.limit)) o << "        <property name=\"limit\" value=\"" << k.limit << "\"/>\n";
      if (std::isfinite(k.reference)) o << "        <property name=\"reference\" value=\"" << k.reference << "\"/>\n";
      o << "      </properties>\n";
      if (!k.pass) {
        const char* tag = k.error ? "error" : "failure";
        o << "      <" << tag << " message=\"" << xmlEscape(k.message) << "\" type=\"" << xmlEscape(k.type) << "\">"
          << xmlEscape(k.message);
        for (const auto& a : k.artifacts) o << "&#10;" << xmlEscape(a);
        o << "</" << tag << ">\n";
      } else {
        o << "      <system-out>" << xmlEscape(k.message) << "</system-out>\n";
      }
      o << "    </testcase>\n";
    }
    o << "  </testsuite>\n";
  }
  o << "</testsuites>\n";
  return o.str();
}

// ---------------------------------------------------------------------------------------
// NumPy .npy, version 1.0: magic, header length (uint16 LE), a Python dict literal padded
// with spaces to a multiple of 64 bytes and ending in '\n', then the raw data.

void writeNpy(const fs::path& file, const NpyArray& a) {
  std::size_t n = 1;
  for (auto s : a.shape) n *= s;
  if (n != a.data.size())
    throw core::Error("writeNpy(" + file.string() + ") : shape holds " + std::to_string(n) + " values, data " +
                      std::to_string(a.data.size()));
  std::string shape = "(";
  for (std::size_t i = 0; i < a.shape.size(); ++i)
    shape += std::to_string(a.shape[i]) + (a.shape.size() == 1 || i + 1 < a.shape.size() ? "," : "");
  shape += ")";
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': " + shape + ", }";
  const std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  io::AtomicPath ap(file);
  {
    std::ofstream out(ap.tmp(), std::ios::binary);
    const unsigned char magic[8] = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0};
    out.write(reinterpret_cast<const char*>(magic), 8);
    const auto len = static_cast<std::uint16_t>(header.size());
    const unsigned char lb[2] = {static_cast<unsigned char>(len & 0xff), static_cast<unsigned char>(len >> 8)};
    out.write(reinterpret_cast<const char*>(lb), 2);
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    out.write(reinterpret_cast<const char*>(a.data.data()),
              static_cast<std::streamsize>(a.data.size() * sizeof(float)));
    if (!out) throw core::Error("writeNpy(" + file.string() + ") : write failed (disk full?)");
  }
  ap.commit();
}

NpyArray readNpy(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw core::Error(file.string() + ": cannot open the .npy file");
  char magic[10];
  in.read(magic, 10);
  if (!in || std::memcmp(magic, "\x93NUMPY", 6) != 0 || magic[6] != 1)
    throw core::Error(file.string() + ": not a NumPy .npy file (version 1.0)");
  const std::size_t len =
      static_cast<unsigned char>(magic[8]) | (static_cast<std::size_t>(static_cast<unsigned char>(magic[9])) << 8);
  std::string header(len, '\0');
  in.read(header.data(), static_cast<std::streamsize>(len));
  if (header.find("'descr': '<f4'") == std::string::npos || header.find("'fortran_order': False") == std::string::npos)
    throw core::Error(file.string() + ": only little-endian float32 C-order .npy files are supported (header " +
                      header + ")");
  const auto p0 = header.find("'shape': (");
  const auto p1 = header.find(')', p0);
  if (p0 == std::string::npos || p1 == std::string::npos)
    throw core::Error(file.string() + ": .npy header without a shape");
  NpyArray a;
  std::stringstream ss(header.substr(p0 + 10, p1 - p0 - 10));
  std::string tok;
  std::size_t n = 1;
  while (std::getline(ss, tok, ',')) {
    if (tok.find_first_not_of(' ') == std::string::npos) continue;
    a.shape.push_back(static_cast<std::size_t>(std::stoull(tok)));
    n *= a.shape.back();
  }
  a.data.resize(n);
  in.read(reinterpret_cast<char*>(a.data.data()), static_cast<std::streamsize>(n * sizeof(float)));
  if (!in) throw core::Error(file.string() + ": .npy file is truncated");
  return a;
}

}  // namespace ogm::pipeline
