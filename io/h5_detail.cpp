#include "io/h5_detail.hpp"

#include <memory>

namespace ogm::io::h5 {

void quiet() {
  static const bool once = [] {
    H5::Exception::dontPrint();
    return true;
  }();
  (void)once;
}

H5::H5File createFile(const std::filesystem::path& p) {
  quiet();
  try {
    return H5::H5File(p.string(), H5F_ACC_TRUNC);
  } catch (const H5::Exception& e) {
    throw core::Error(p.string() + ": cannot create HDF5 file (" + e.getDetailMsg() + ")");
  }
}

H5::H5File openFile(const std::filesystem::path& p, bool read_write) {
  quiet();
  std::error_code ec;
  if (!std::filesystem::exists(p, ec)) throw core::Error(p.string() + ": file does not exist");
  try {
    if (!H5::H5File::isHdf5(p.string())) throw core::Error(p.string() + ": not an HDF5 file");
    return H5::H5File(p.string(), read_write ? H5F_ACC_RDWR : H5F_ACC_RDONLY);
  } catch (const H5::Exception& e) {
    throw core::Error(p.string() + ": cannot open HDF5 file (" + e.getDetailMsg() + ")");
  }
}

bool hasChild(const H5::Group& g, const std::string& name) { return g.nameExists(name); }

std::size_t product(const Dims& d) {
  std::size_t n = 1;
  for (auto x : d) n *= static_cast<std::size_t>(x);
  return n;
}

Dims dimsOf(const H5::DataSet& ds) {
  H5::DataSpace s = ds.getSpace();
  Dims d(static_cast<std::size_t>(s.getSimpleExtentNdims()));
  if (!d.empty()) s.getSimpleExtentDims(d.data());
  return d;
}

void writeStringAttr(H5::H5Object& obj, const std::string& name, const std::string& value) {
  if (obj.attrExists(name)) obj.removeAttr(name);
  H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
  t.setCset(H5T_CSET_UTF8);
  H5::Attribute a = obj.createAttribute(name, t, H5::DataSpace(H5S_SCALAR));
  a.write(t, value);
}

std::string readStringAttr(const H5::H5Object& obj, const std::string& name) {
  if (!obj.attrExists(name)) throw core::Error("h5::readStringAttr(...) : attribute '" + name + "' missing");
  H5::Attribute a = obj.openAttribute(name);
  std::string v;
  a.read(a.getStrType(), v);
  return v;
}

bool hasAttr(const H5::H5Object& obj, const std::string& name) { return obj.attrExists(name); }

namespace {
H5::StrType vlenUtf8() {
  H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
  t.setCset(H5T_CSET_UTF8);
  return t;
}
}  // namespace

H5::DSetCreatPropList untimedDatasetPlist() {
  H5::DSetCreatPropList plist;
  if (H5Pset_obj_track_times(plist.getId(), false) < 0)
    throw core::Error("h5::untimedDatasetPlist: cannot turn off object times");
  return plist;
}

H5::Group createGroup(H5::Group& parent, const std::string& name) {
  H5::PropList gcpl(H5P_GROUP_CREATE);  // a new list of that class, closed by its destructor
  if (H5Pset_obj_track_times(gcpl.getId(), false) < 0)
    throw core::Error("h5::createGroup: cannot turn off object times for group '" + name + "'");
  const hid_t id = H5Gcreate2(parent.getId(), name.c_str(), H5P_DEFAULT, gcpl.getId(), H5P_DEFAULT);
  if (id < 0) throw core::Error("h5::createGroup: cannot create group '" + name + "'");
  // H5::Group(hid_t) takes a reference of its own; the guard drops the creation's, also
  // when the constructor throws
  const std::unique_ptr<const hid_t, void (*)(const hid_t*)> guard(&id, [](const hid_t* g) { H5Gclose(*g); });
  return H5::Group(id);
}

H5::DataSet writeStrings(H5::Group& g, const std::string& name, const std::vector<std::string>& values) {
  const hsize_t n = values.size();
  H5::DataSpace space(1, &n);
  H5::DataSet ds = g.createDataSet(name, vlenUtf8(), space, untimedDatasetPlist());
  std::vector<const char*> ptrs;
  for (const auto& s : values) ptrs.push_back(s.c_str());
  if (n > 0) ds.write(ptrs.data(), vlenUtf8());
  return ds;
}

H5::DataSet createExtendibleStrings(H5::Group& g, const std::string& name) {
  const hsize_t zero = 0, maxd = H5S_UNLIMITED, chunk = 256;
  H5::DataSpace space(1, &zero, &maxd);
  H5::DSetCreatPropList plist = untimedDatasetPlist();
  plist.setChunk(1, &chunk);
  return g.createDataSet(name, vlenUtf8(), space, plist);
}

void appendStrings(H5::DataSet& ds, const std::vector<std::string>& values) {
  if (values.empty()) return;
  H5::DataSpace fs = ds.getSpace();
  hsize_t n = 0;
  fs.getSimpleExtentDims(&n);
  const hsize_t start = n, count = values.size();
  n += count;
  ds.extend(&n);
  fs = ds.getSpace();
  fs.selectHyperslab(H5S_SELECT_SET, &count, &start);
  H5::DataSpace ms(1, &count);
  std::vector<const char*> ptrs;
  for (const auto& s : values) ptrs.push_back(s.c_str());
  ds.write(ptrs.data(), vlenUtf8(), ms, fs);
}

std::vector<std::string> readStrings(const H5::DataSet& ds) {
  const Dims d = dimsOf(ds);
  const std::size_t n = d.empty() ? 0 : d[0];
  std::vector<std::string> out;
  if (n == 0) return out;
  std::vector<char*> ptrs(n, nullptr);
  H5::StrType t = vlenUtf8();
  ds.read(ptrs.data(), t);
  for (auto* p : ptrs) out.emplace_back(p ? p : "");
  H5::DataSpace s = ds.getSpace();
  H5Dvlen_reclaim(t.getId(), s.getId(), H5P_DEFAULT, ptrs.data());
  return out;
}

}  // namespace ogm::io::h5
