#include "io/checkpoint.hpp"

#include "core/error.hpp"
#include "io/atomic.hpp"
#include "io/h5_detail.hpp"

namespace ogm::io {
namespace fs = std::filesystem;

std::size_t NamedTensor::numel() const {
  std::size_t n = 1;
  for (auto d : shape) n *= static_cast<std::size_t>(d);
  return n;
}

namespace {

void writeGroup(H5::H5File& f, const std::string& group, const std::vector<NamedTensor>& ts) {
  H5::Group g = h5::createGroup(f, group);
  for (const auto& t : ts) {
    if (t.numel() != t.data.size())
      throw core::Error("writeCheckpoint(...) : tensor '" + t.name + "' has " + std::to_string(t.data.size()) +
                        " values for shape of " + std::to_string(t.numel()));
    if (t.name.empty() || t.name.find('/') != std::string::npos)
      throw core::Error("writeCheckpoint(...) : bad tensor name '" + t.name + "'");
    h5::Dims dims(t.shape.begin(), t.shape.end());
    if (dims.empty()) dims.push_back(1);  // scalars as [1]
    h5::writeArray(g, t.name, t.data.data(), dims);
  }
}

std::vector<NamedTensor> readGroup(const H5::H5File& f, const std::string& group) {
  std::vector<NamedTensor> out;
  if (!h5::hasChild(f, group)) return out;
  H5::Group g = f.openGroup(group);
  const hsize_t n = g.getNumObjs();
  for (hsize_t i = 0; i < n; ++i) {
    NamedTensor t;
    t.name = g.getObjnameByIdx(i);
    H5::DataSet ds = g.openDataSet(t.name);
    if (ds.getTypeClass() != H5T_FLOAT) throw core::Error("tensor '" + group + "/" + t.name + "' is not float");
    h5::Dims d;
    t.data = h5::readArray<float>(ds, &d);
    t.shape.assign(d.begin(), d.end());
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace

void writeCheckpoint(const fs::path& file, const Checkpoint& ckpt, bool with_optimizer) {
  AtomicPath out(file);
  try {
    H5::H5File f = h5::createFile(out.tmp());
    h5::writeStringAttr(f, "format", kCheckpointFormat);
    h5::writeStringAttr(f, "header", ckpt.header.dump());
    writeGroup(f, "params", ckpt.params);
    if (with_optimizer && !ckpt.optimizer.empty()) writeGroup(f, "optimizer", ckpt.optimizer);
    f.close();
  } catch (const H5::Exception& e) {
    throw core::Error(file.string() + ": cannot write checkpoint (" + e.getDetailMsg() + ")");
  }
  out.commit();
}

namespace {
H5::H5File openCheckpoint(const fs::path& file) {
  H5::H5File f;
  try {
    f = h5::openFile(file);
  } catch (const core::Error& e) {
    throw core::Error(std::string(e.what()) + " (expected an ogmsim checkpoint; truncated or not a checkpoint?)");
  }
  if (!h5::hasAttr(f, "format") || h5::readStringAttr(f, "format") != kCheckpointFormat)
    throw core::Error(file.string() + ": not an ogmsim checkpoint (no '" + std::string(kCheckpointFormat) +
                      "' format attribute)");
  return f;
}
nlohmann::json parseHeader(const fs::path& file, const H5::H5File& f) {
  try {
    return nlohmann::json::parse(h5::readStringAttr(f, "header"));
  } catch (const nlohmann::json::exception& e) {
    throw core::Error(file.string() + ": checkpoint header is not valid JSON (" + e.what() + ")");
  }
}
}  // namespace

nlohmann::json readCheckpointHeader(const fs::path& file) {
  try {
    H5::H5File f = openCheckpoint(file);
    return parseHeader(file, f);
  } catch (const H5::Exception& e) {
    throw core::Error(file.string() + ": truncated or corrupt checkpoint (" + e.getDetailMsg() + ")");
  }
}

Checkpoint readCheckpoint(const fs::path& file, bool with_optimizer) {
  Checkpoint c;
  try {
    H5::H5File f = openCheckpoint(file);
    c.header = parseHeader(file, f);
    c.params = readGroup(f, "params");
    if (with_optimizer) c.optimizer = readGroup(f, "optimizer");
  } catch (const H5::Exception& e) {
    throw core::Error(file.string() + ": truncated or corrupt checkpoint (" + e.getDetailMsg() + ")");
  } catch (const core::Error& e) {
    const std::string m = e.what();
    if (m.rfind(file.string(), 0) == 0) throw;
    throw core::Error(file.string() + ": " + m);
  }
  if (c.params.empty()) throw core::Error(file.string() + ": checkpoint holds no parameters");
  return c;
}

}  // namespace ogm::io
