#pragma once
// Internal to io/: thin helpers over HDF5's official C++ API (H5Cpp). Only io/*.cpp
// include this header; public io headers expose plain C++ types, so no other folder
// sees HDF5. H5Cpp objects are RAII already; these helpers add error messages that
// name the file and dataset, chunking/compression defaults and typed reads.
#include <H5Cpp.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.hpp"

namespace ogm::io::h5 {

using Dims = std::vector<hsize_t>;

template <typename T>
const H5::PredType& predType() {
  if constexpr (std::is_same_v<T, float>)
    return H5::PredType::NATIVE_FLOAT;
  else if constexpr (std::is_same_v<T, double>)
    return H5::PredType::NATIVE_DOUBLE;
  else if constexpr (std::is_same_v<T, std::uint8_t>)
    return H5::PredType::NATIVE_UINT8;
  else if constexpr (std::is_same_v<T, std::int8_t>)
    return H5::PredType::NATIVE_INT8;
  else if constexpr (std::is_same_v<T, std::uint16_t>)
    return H5::PredType::NATIVE_UINT16;
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return H5::PredType::NATIVE_INT32;
  else if constexpr (std::is_same_v<T, std::uint32_t>)
    return H5::PredType::NATIVE_UINT32;
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return H5::PredType::NATIVE_INT64;
  else if constexpr (std::is_same_v<T, std::uint64_t>)
    return H5::PredType::NATIVE_UINT64;
  else
    static_assert(!sizeof(T*), "unsupported HDF5 element type");
}

/// Silence HDF5's own error stack printing (we throw core::Error instead). Idempotent.
void quiet();

/// Create (truncate) a file; throws core::Error naming the path.
H5::H5File createFile(const std::filesystem::path& p);
/// Open an existing file read-only (or read-write); throws core::Error naming the path
/// when it is missing or not an HDF5 file.
H5::H5File openFile(const std::filesystem::path& p, bool read_write = false);

bool hasChild(const H5::Group& g, const std::string& name);

/// A dataset creation property list whose objects carry no modification times, so the
/// same content gives the same bytes (HDF5 stamps every object by default).
H5::DSetCreatPropList untimedDatasetPlist();
/// Create a group without modification times (see untimedDatasetPlist).
H5::Group createGroup(H5::Group& parent, const std::string& name);
std::size_t product(const Dims& d);

/// Write a whole array as a dataset. `chunk` empty = contiguous; deflate 0..9.
template <typename T>
H5::DataSet writeArray(H5::Group& g, const std::string& name, const T* data, const Dims& dims, const Dims& chunk = {},
                       int deflate = 4) {
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
  H5::DSetCreatPropList plist = untimedDatasetPlist();
  if (!chunk.empty() && product(dims) > 0) {
    plist.setChunk(static_cast<int>(chunk.size()), chunk.data());
    if (deflate > 0) {
      plist.setShuffle();
      plist.setDeflate(deflate);
    }
  }
  H5::DataSet ds = g.createDataSet(name, predType<T>(), space, plist);
  if (product(dims) > 0) ds.write(data, predType<T>());
  return ds;
}

/// Create a dataset extendible along its first axis (initially 0 rows), chunked with
/// `chunk` (first entry usually 1 = one sequence per chunk), compressed.
template <typename T>
H5::DataSet createExtendible(H5::Group& g, const std::string& name, const Dims& row_dims, const Dims& chunk,
                             int deflate = 4) {
  Dims dims{0};
  Dims maxd{H5S_UNLIMITED};
  for (auto d : row_dims) {
    dims.push_back(d);
    maxd.push_back(d);
  }
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data(), maxd.data());
  H5::DSetCreatPropList plist = untimedDatasetPlist();
  plist.setChunk(static_cast<int>(chunk.size()), chunk.data());
  if (deflate > 0) {
    plist.setShuffle();
    plist.setDeflate(deflate);
  }
  return g.createDataSet(name, predType<T>(), space, plist);
}

/// Append `rows` rows (each the product of the dataset's trailing dims) to an extendible dataset.
template <typename T>
void appendRows(H5::DataSet& ds, const T* data, hsize_t rows) {
  H5::DataSpace fs = ds.getSpace();
  Dims dims(static_cast<std::size_t>(fs.getSimpleExtentNdims()));
  fs.getSimpleExtentDims(dims.data());
  const hsize_t start = dims[0];
  dims[0] += rows;
  ds.extend(dims.data());
  fs = ds.getSpace();
  Dims offset(dims.size(), 0), count = dims;
  offset[0] = start;
  count[0] = rows;
  fs.selectHyperslab(H5S_SELECT_SET, count.data(), offset.data());
  H5::DataSpace ms(static_cast<int>(count.size()), count.data());
  ds.write(data, predType<T>(), ms, fs);
}

Dims dimsOf(const H5::DataSet& ds);

/// Read a whole dataset; throws core::Error (naming `what`) if its element type class
/// differs from T's.
template <typename T>
std::vector<T> readArray(const H5::DataSet& ds, Dims* dims_out = nullptr) {
  const Dims d = dimsOf(ds);
  if (dims_out) *dims_out = d;
  std::vector<T> out(product(d));
  if (!out.empty()) ds.read(out.data(), predType<T>());
  return out;
}

/// Read rows [first, first + count) along axis 0.
template <typename T>
std::vector<T> readRows(const H5::DataSet& ds, hsize_t first, hsize_t count) {
  Dims d = dimsOf(ds);
  if (d.empty() || first + count > d[0]) {
    throw core::Error("h5::readRows(...) : rows [" + std::to_string(first) + ", " + std::to_string(first + count) +
                      ") outside dataset of " + std::to_string(d.empty() ? 0 : d[0]) + " rows");
  }
  H5::DataSpace fs = ds.getSpace();
  Dims offset(d.size(), 0), cnt = d;
  offset[0] = first;
  cnt[0] = count;
  fs.selectHyperslab(H5S_SELECT_SET, cnt.data(), offset.data());
  H5::DataSpace ms(static_cast<int>(cnt.size()), cnt.data());
  std::vector<T> out(product(cnt));
  if (!out.empty()) ds.read(out.data(), predType<T>(), ms, fs);
  return out;
}

void writeStringAttr(H5::H5Object& obj, const std::string& name, const std::string& value);
std::string readStringAttr(const H5::H5Object& obj, const std::string& name);
bool hasAttr(const H5::H5Object& obj, const std::string& name);

template <typename T>
void writeScalarAttr(H5::H5Object& obj, const std::string& name, T value) {
  if (obj.attrExists(name)) obj.removeAttr(name);
  H5::Attribute a = obj.createAttribute(name, predType<T>(), H5::DataSpace(H5S_SCALAR));
  a.write(predType<T>(), &value);
}
template <typename T>
T readScalarAttr(const H5::H5Object& obj, const std::string& name) {
  T v{};
  obj.openAttribute(name).read(predType<T>(), &v);
  return v;
}

/// Variable-length UTF-8 string array datasets (h5py reads them as bytes/str).
H5::DataSet writeStrings(H5::Group& g, const std::string& name, const std::vector<std::string>& values);
H5::DataSet createExtendibleStrings(H5::Group& g, const std::string& name);
void appendStrings(H5::DataSet& ds, const std::vector<std::string>& values);
std::vector<std::string> readStrings(const H5::DataSet& ds);

}  // namespace ogm::io::h5
