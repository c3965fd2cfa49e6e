#include "io/predictions.hpp"

#include "core/error.hpp"
#include "io/atomic.hpp"
#include "io/h5_detail.hpp"

namespace ogm::io {
namespace fs = std::filesystem;
namespace {
constexpr const char* kFormat = "ogmsim-predictions/1";
}

struct PredictionWriter::Impl {
  AtomicPath path;
  PredictionInfo info;
  H5::H5File file;
  H5::DataSet eogm, smgm, latency;
  std::size_t n = 0;
  explicit Impl(const fs::path& p, const PredictionInfo& i) : path(p), info(i) {}
};

PredictionWriter::PredictionWriter(const fs::path& file, const PredictionInfo& info)
    : impl_(std::make_unique<Impl>(file, info)) {
  const auto P = static_cast<hsize_t>(info.predicted_frames);
  const auto H = static_cast<hsize_t>(info.grid.rows), W = static_cast<hsize_t>(info.grid.cols);
  try {
    impl_->file = h5::createFile(impl_->path.tmp());
    auto& f = impl_->file;
    h5::writeStringAttr(f, "format", kFormat);
    h5::writeStringAttr(f, "source_data_hash", info.source_data_hash);
    h5::writeStringAttr(f, "split", info.split);
    h5::writeStringAttr(f, "checkpoint_hash", info.checkpoint_hash);
    h5::writeStringAttr(f, "model_type", info.model_type);
    h5::writeStringAttr(f, "label_variant", info.label_variant);
    h5::writeStringAttr(f, "provenance", info.provenance_json);
    h5::writeScalarAttr<std::int32_t>(f, "num_classes", info.num_classes);
    h5::writeScalarAttr<std::int32_t>(f, "observed_frames", info.observed_frames);
    h5::writeScalarAttr<std::int32_t>(f, "predicted_frames", info.predicted_frames);
    h5::writeScalarAttr<std::int32_t>(f, "grid_rows", info.grid.rows);
    h5::writeScalarAttr<std::int32_t>(f, "grid_cols", info.grid.cols);
    h5::writeScalarAttr<double>(f, "grid_resolution", info.grid.resolution);
    impl_->eogm = h5::createExtendible<float>(f, "pred_eogm", {P, 2, H, W}, {1, 1, 2, H, W});
    if (info.num_classes > 0) {
      const auto K = static_cast<hsize_t>(info.num_classes);
      impl_->smgm = h5::createExtendible<float>(f, "pred_smgm", {P, K, H, W}, {1, 1, K, H, W});
    }
    impl_->latency = h5::createExtendible<float>(f, "latency_ms", {}, {1024}, 0);
  } catch (const H5::Exception& e) {
    throw core::Error(file.string() + ": cannot create prediction file (" + e.getDetailMsg() + ")");
  }
}

PredictionWriter::~PredictionWriter() = default;

void PredictionWriter::append(const float* eogm, const float* smgm, float latency_ms) {
  if ((smgm != nullptr) != (impl_->info.num_classes > 0))
    throw core::Error("PredictionWriter::append(...) : pred_smgm given for a file without classes or missing");
  try {
    h5::appendRows(impl_->eogm, eogm, 1);
    if (smgm) h5::appendRows(impl_->smgm, smgm, 1);
    h5::appendRows(impl_->latency, &latency_ms, 1);
  } catch (const H5::Exception& e) {
    throw core::Error(impl_->path.target().string() + ": cannot write prediction (" + e.getDetailMsg() + ")");
  }
  ++impl_->n;
}

std::size_t PredictionWriter::size() const { return impl_->n; }

void PredictionWriter::commit() {
  try {
    impl_->eogm.close();
    if (impl_->info.num_classes > 0) impl_->smgm.close();
    impl_->latency.close();
    impl_->file.close();
  } catch (const H5::Exception& e) {
    throw core::Error(impl_->path.target().string() + ": cannot finish prediction file (" + e.getDetailMsg() + ")");
  }
  impl_->path.commit();
}

struct PredictionReader::Impl {
  fs::path path;
  H5::H5File file;
  PredictionInfo info;
  H5::DataSet eogm, smgm;
  std::size_t n = 0;
};

PredictionReader::PredictionReader(const fs::path& file) : impl_(std::make_unique<Impl>()) {
  impl_->path = file;
  impl_->file = h5::openFile(file);
  auto& f = impl_->file;
  auto& info = impl_->info;
  try {
    if (!h5::hasAttr(f, "format") || h5::readStringAttr(f, "format") != kFormat)
      throw core::Error(file.string() + ": not an ogmsim prediction file (no '" + std::string(kFormat) +
                        "' format attribute)");
    if (!h5::hasChild(f, "pred_eogm")) throw core::Error(file.string() + ": no 'pred_eogm' dataset");
    info.source_data_hash = h5::readStringAttr(f, "source_data_hash");
    info.split = h5::readStringAttr(f, "split");
    info.checkpoint_hash = h5::readStringAttr(f, "checkpoint_hash");
    info.model_type = h5::readStringAttr(f, "model_type");
    info.label_variant = h5::readStringAttr(f, "label_variant");
    info.provenance_json = h5::readStringAttr(f, "provenance");
    info.num_classes = h5::readScalarAttr<std::int32_t>(f, "num_classes");
    info.observed_frames = h5::readScalarAttr<std::int32_t>(f, "observed_frames");
    info.predicted_frames = h5::readScalarAttr<std::int32_t>(f, "predicted_frames");
    info.grid.rows = h5::readScalarAttr<std::int32_t>(f, "grid_rows");
    info.grid.cols = h5::readScalarAttr<std::int32_t>(f, "grid_cols");
    info.grid.resolution = h5::readScalarAttr<double>(f, "grid_resolution");
    impl_->eogm = f.openDataSet("pred_eogm");
    const auto d = h5::dimsOf(impl_->eogm);
    if (d.size() != 5 || d[1] != static_cast<hsize_t>(info.predicted_frames) || d[2] != 2 ||
        d[3] != static_cast<hsize_t>(info.grid.rows) || d[4] != static_cast<hsize_t>(info.grid.cols))
      throw core::Error(file.string() + ": 'pred_eogm' shape does not match its attributes");
    impl_->n = d[0];
    if (info.num_classes > 0) impl_->smgm = f.openDataSet("pred_smgm");
  } catch (const H5::Exception& e) {
    throw core::Error(file.string() + ": corrupt prediction file (" + e.getDetailMsg() + ")");
  }
}

PredictionReader::~PredictionReader() = default;
const PredictionInfo& PredictionReader::info() const { return impl_->info; }
std::size_t PredictionReader::size() const { return impl_->n; }

std::vector<float> PredictionReader::eogm(std::size_t i) const {
  if (i >= impl_->n)
    throw core::Error("PredictionReader::eogm(" + std::to_string(i) + ") : file has " + std::to_string(impl_->n) +
                      " samples");
  try {
    return h5::readRows<float>(impl_->eogm, i, 1);
  } catch (const H5::Exception& e) {
    throw core::Error(impl_->path.string() + ": cannot read pred_eogm (" + e.getDetailMsg() + ")");
  }
}

std::vector<float> PredictionReader::smgm(std::size_t i) const {
  if (impl_->info.num_classes <= 0) throw core::Error(impl_->path.string() + ": prediction file has no 'pred_smgm'");
  if (i >= impl_->n)
    throw core::Error("PredictionReader::smgm(" + std::to_string(i) + ") : file has " + std::to_string(impl_->n) +
                      " samples");
  try {
    return h5::readRows<float>(impl_->smgm, i, 1);
  } catch (const H5::Exception& e) {
    throw core::Error(impl_->path.string() + ": cannot read pred_smgm (" + e.getDetailMsg() + ")");
  }
}

std::vector<float> PredictionReader::latencyMs() const {
  try {
    return h5::readArray<float>(impl_->file.openDataSet("latency_ms"));
  } catch (const H5::Exception& e) {
    throw core::Error(impl_->path.string() + ": cannot read latency_ms (" + e.getDetailMsg() + ")");
  }
}

}  // namespace ogm::io
