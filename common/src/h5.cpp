// HDF5 access: see frag/h5.h.
#include "frag/h5.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>

#include "frag/error.h"

namespace frag::h5 {
namespace {

// HDF5 prints its own error stacks unless told not to; we report our own.
// And the library registers no exit handler of its own: after a close that
// failed (a full disk) the 1.10 library keeps a half-closed file that its
// handler would close again, and crash; run_tool closes the library itself,
// in order, when nothing failed (frag/cli.h).
struct SilenceHdf5 {
  SilenceHdf5() {
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
} silence_hdf5;

// Set when an H5Fclose failed: the library's state of that file must not be
// touched again (not even listed), so nothing more is closed.
std::atomic<bool> close_failed{false};

// The system's reason for the last failed HDF5 call ("File too large", "No
// space left on device"), from the library's error stack; clears the stack.
herr_t take_reason(unsigned n, const H5E_error2_t* e, void* data) {
  auto* out = static_cast<std::string*>(data);
  if (!e->desc) return 0;
  const std::string d = e->desc;
  const auto at = d.find("error message = '");
  if (at != std::string::npos) {
    const auto from = at + 17, to = d.find('\'', from);
    *out = d.substr(from, to == std::string::npos ? std::string::npos : to - from);
    return 1;  // the system's reason: enough
  }
  if (out->empty()) *out = d;
  return 0;
}

std::string last_reason() {
  std::string r;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, take_reason, &r);
  H5Eclear2(H5E_DEFAULT);
  return r.empty() ? std::string("the HDF5 library reports a write error") : r;
}

std::mutex failures_mutex;
std::map<std::string, std::string>& write_failures() {
  static std::map<std::string, std::string> m;
  return m;
}

template <class T>
hid_t mem_type();
template <> hid_t mem_type<double>() { return H5T_NATIVE_DOUBLE; }
template <> hid_t mem_type<float>() { return H5T_NATIVE_FLOAT; }
template <> hid_t mem_type<std::int32_t>() { return H5T_NATIVE_INT32; }
template <> hid_t mem_type<std::int64_t>() { return H5T_NATIVE_INT64; }
template <> hid_t mem_type<std::uint8_t>() { return H5T_NATIVE_UINT8; }
template <> hid_t mem_type<std::uint32_t>() { return H5T_NATIVE_UINT32; }

template <class T>
const char* type_name();
template <> const char* type_name<double>() { return "float64"; }
template <> const char* type_name<float>() { return "float32"; }
template <> const char* type_name<std::int32_t>() { return "int32"; }
template <> const char* type_name<std::int64_t>() { return "int64"; }
template <> const char* type_name<std::uint8_t>() { return "uint8"; }
template <> const char* type_name<std::uint32_t>() { return "uint32"; }

std::string join_path(const std::string& base, const std::string& name) {
  if (base.empty() || base == "/") return "/" + name;
  return base + "/" + name;
}

std::string dims_text(const std::vector<std::size_t>& d) {
  std::ostringstream s;
  for (std::size_t i = 0; i < d.size(); ++i) s << (i ? " x " : "") << d[i];
  if (d.empty()) s << "scalar";
  return s.str();
}

std::string expect_text(const std::vector<long long>& d) {
  std::ostringstream s;
  for (std::size_t i = 0; i < d.size(); ++i) {
    s << (i ? " x " : "");
    if (d[i] < 0) s << "n"; else s << d[i];
  }
  return s.str();
}

Handle string_type() {
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);
  return Handle(t);
}

// The type of strings written: fixed-length UTF-8 of `size` bytes, padded with
// nulls (stored where the checksums cover them, unlike variable-length ones).
Handle fixed_string_type(std::size_t size) {
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, std::max<std::size_t>(size, 1));
  H5Tset_strpad(t, H5T_STR_NULLPAD);
  H5Tset_cset(t, H5T_CSET_UTF8);
  return Handle(t);
}

void write_string_attr(hid_t obj, const std::string& name, const std::string& value, const std::string& where) {
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  Handle type = fixed_string_type(value.size());
  Handle space(H5Screate(H5S_SCALAR));
  Handle a(H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT));
  if (!a.valid()) throw output_error(where + ": cannot create attribute '" + name + "': " + last_reason());
  std::string buf = value;
  buf.resize(std::max<std::size_t>(value.size(), 1), '\0');
  if (H5Awrite(a.get(), type.get(), buf.data()) < 0)
    throw output_error(where + ": cannot write attribute '" + name + "': " + last_reason());
}

// Chunked, with a Fletcher32 checksum of every chunk (and shuffle + deflate
// when `compress` and the dataset is large enough to pay): chunks of whole
// rows, at most 64 Ki values (the whole dataset when smaller).
void set_layout(hid_t dcpl, const std::vector<hsize_t>& hd, bool compress) {
  std::size_t total = 1;
  for (auto d : hd) total *= d;
  if (hd.empty() || total == 0) return;  // nothing stored: nothing to check
  const std::size_t row = total / hd[0];
  std::vector<hsize_t> chunk(hd);
  chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(hd[0], (1u << 16) / std::max<std::size_t>(row, 1)));
  H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data());
  if (compress && total >= 4096) {
    H5Pset_shuffle(dcpl);
    H5Pset_deflate(dcpl, 4);
  }
  H5Pset_fletcher32(dcpl);
}

std::string read_string_attr(hid_t obj, const std::string& name, const std::string& where) {
  Handle a(H5Aopen(obj, name.c_str(), H5P_DEFAULT));
  if (!a.valid()) throw input_error(where + ": missing attribute '" + name + "'");
  Handle ftype(H5Aget_type(a.get()));
  if (H5Tget_class(ftype.get()) != H5T_STRING)
    throw input_error(where + ": attribute '" + name + "' is not a string");
  if (H5Tis_variable_str(ftype.get()) > 0) {
    Handle type = string_type();
    char* p = nullptr;
    if (H5Aread(a.get(), type.get(), &p) < 0) throw input_error(where + ": cannot read attribute '" + name + "'");
    std::string s = p ? p : "";
    if (p) H5free_memory(p);
    return s;
  }
  std::size_t n = H5Tget_size(ftype.get());
  std::string s(n, '\0');
  if (H5Aread(a.get(), ftype.get(), s.data()) < 0)
    throw input_error(where + ": cannot read attribute '" + name + "' (corrupt file?): " + last_reason());
  s.erase(std::find(s.begin(), s.end(), '\0'), s.end());
  return s;
}

// The element count of a dataset of dims `d`, refused (before anything is allocated)
// when it overflows or when its declared bytes could not come from the file: a
// contiguous dataset is at most the file's size, a chunked (compressed) one at most
// 1100 times it (deflate's limit is about 1032:1) and what it stores.
std::size_t checked_size(hid_t ds, hid_t ftype, const std::vector<std::size_t>& d, const std::string& file,
                         const std::string& where) {
  const std::size_t elem = std::max<std::size_t>(H5Tget_size(ftype), 1);
  long double bytes = static_cast<long double>(elem);
  std::size_t total = 1;
  for (auto x : d) {
    bytes *= static_cast<long double>(x);
    total *= x;
  }
  if (total == 0) return 0;
  std::error_code ec;
  const long double fsize = static_cast<long double>(std::filesystem::file_size(file, ec));
  Handle dcpl(H5Dget_create_plist(ds));
  const bool chunked = dcpl.valid() && H5Pget_layout(dcpl.get()) == H5D_CHUNKED;
  const long double limit = ec ? bytes : chunked ? 1100.0L * fsize + (1 << 20) : fsize;
  if (bytes > 1.8e19L || bytes > limit) {
    std::ostringstream m;
    m << where << ": declares " << dims_text(d) << " values (" << static_cast<double>(bytes)
      << " bytes), more than the file's " << static_cast<double>(fsize) << " bytes can hold (corrupt or truncated file)";
    throw input_error(m.str());
  }
  return total;
}

}  // namespace

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    close();
    id_ = o.id_;
    o.id_ = H5I_INVALID_HID;
  }
  return *this;
}

void Handle::close() {
  if (id_ < 0) return;
  switch (H5Iget_type(id_)) {
    case H5I_FILE: H5Fclose(id_); break;
    case H5I_GROUP: H5Gclose(id_); break;
    case H5I_DATASET: H5Dclose(id_); break;
    case H5I_DATASPACE: H5Sclose(id_); break;
    case H5I_DATATYPE: H5Tclose(id_); break;
    case H5I_ATTR: H5Aclose(id_); break;
    case H5I_GENPROP_LST: H5Pclose(id_); break;
    default: break;
  }
  id_ = H5I_INVALID_HID;
}

std::string Group::where(const std::string& name) const {
  return "file '" + file_ + "', '" + join_path(path_, name) + "'";
}

bool Group::has(const std::string& name) const {
  // Check each component so that a missing intermediate group is not an error.
  std::string partial;
  std::stringstream ss(name);
  std::string item;
  while (std::getline(ss, item, '/')) {
    if (item.empty()) continue;
    partial = partial.empty() ? item : partial + "/" + item;
    if (H5Lexists(id(), partial.c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return !partial.empty();
}

std::vector<std::string> Group::children() const {
  std::vector<std::string> names;
  H5G_info_t info;
  if (H5Gget_info(id(), &info) < 0) return names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    ssize_t n = H5Lget_name_by_idx(id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (n < 0) continue;
    std::string s(static_cast<std::size_t>(n) + 1, '\0');
    H5Lget_name_by_idx(id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, s.data(), s.size(), H5P_DEFAULT);
    s.resize(static_cast<std::size_t>(n));
    names.push_back(s);
  }
  return names;
}

Group Group::create_group(const std::string& name) const {
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  Handle g(H5Gcreate2(id(), name.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT));
  if (!g.valid()) throw output_error(where(name) + ": cannot create group: " + last_reason());
  return Group(std::move(g), file_, join_path(path_, name));
}

Group Group::open_group(const std::string& name) const {
  if (!has(name)) throw input_error(where(name) + ": missing group");
  Handle g(H5Gopen2(id(), name.c_str(), H5P_DEFAULT));
  if (!g.valid()) throw input_error(where(name) + ": cannot open as a group (not one, or corrupt): " + last_reason());
  return Group(std::move(g), file_, join_path(path_, name));
}

template <class T>
void Group::write(const std::string& name, std::span<const T> data, const std::vector<std::size_t>& dims,
                  const std::string& units, WriteOptions opt) const {
  std::size_t total = 1;
  for (auto d : dims) total *= d;
  if (total != data.size())
    throw Error(ExitCode::internal, where(name) + ": data size " + std::to_string(data.size()) +
                                        " does not match dims " + dims_text(dims));
  std::vector<hsize_t> hd(dims.begin(), dims.end());
  Handle space(H5Screate_simple(static_cast<int>(hd.size()), hd.data(), nullptr));
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  set_layout(dcpl.get(), hd, opt.compress);
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  if (has(name)) H5Ldelete(id(), name.c_str(), H5P_DEFAULT);
  Handle ds(H5Dcreate2(id(), name.c_str(), mem_type<T>(), space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT));
  if (!ds.valid()) throw output_error(where(name) + ": cannot create dataset: " + last_reason());
  if (total > 0 && H5Dwrite(ds.get(), mem_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    throw output_error(where(name) + ": cannot write dataset: " + last_reason());
  write_string_attr(ds.get(), "units", units.empty() ? "1" : units, where(name));
}

void Group::write_strings(const std::string& name, const std::vector<std::string>& values) const {
  hsize_t n = values.size();
  std::size_t width = 1;
  for (const auto& v : values) width = std::max(width, v.size());
  Handle space(H5Screate_simple(1, &n, nullptr));
  Handle type = fixed_string_type(width);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  set_layout(dcpl.get(), {n}, false);
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  if (has(name)) H5Ldelete(id(), name.c_str(), H5P_DEFAULT);
  Handle ds(H5Dcreate2(id(), name.c_str(), type.get(), space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT));
  if (!ds.valid()) throw output_error(where(name) + ": cannot create dataset: " + last_reason());
  std::string buf(static_cast<std::size_t>(n) * width, '\0');
  for (std::size_t i = 0; i < values.size(); ++i) buf.replace(i * width, values[i].size(), values[i]);
  if (n > 0 && H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
    throw output_error(where(name) + ": cannot write dataset: " + last_reason());
  write_string_attr(ds.get(), "units", "text", where(name));
}

std::vector<std::size_t> Group::dims(const std::string& name) const {
  if (!has(name)) throw input_error(where(name) + ": missing dataset");
  Handle ds(H5Dopen2(id(), name.c_str(), H5P_DEFAULT));
  if (!ds.valid()) throw input_error(where(name) + ": cannot open as a dataset (not one, or corrupt): " + last_reason());
  Handle space(H5Dget_space(ds.get()));
  int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> hd(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), hd.data(), nullptr);
  return std::vector<std::size_t>(hd.begin(), hd.end());
}

std::string Group::units(const std::string& name) const {
  if (!has(name)) throw input_error(where(name) + ": missing dataset");
  Handle ds(H5Dopen2(id(), name.c_str(), H5P_DEFAULT));
  if (!ds.valid()) throw input_error(where(name) + ": cannot open as a dataset (not one, or corrupt): " + last_reason());
  if (H5Aexists(ds.get(), "units") <= 0) return "";
  return read_string_attr(ds.get(), "units", where(name));
}

template <class T>
std::vector<T> Group::read(const std::string& name, const Expect& expect, std::vector<std::size_t>* dims_out) const {
  if (!has(name)) throw input_error(where(name) + ": missing dataset");
  Handle ds(H5Dopen2(id(), name.c_str(), H5P_DEFAULT));
  if (!ds.valid()) throw input_error(where(name) + ": cannot open as a dataset (not one, or corrupt): " + last_reason());
  Handle ftype(H5Dget_type(ds.get()));
  H5T_class_t cls = H5Tget_class(ftype.get());
  bool want_float = std::is_floating_point_v<T>;
  if ((cls == H5T_FLOAT) != want_float || (cls != H5T_FLOAT && cls != H5T_INTEGER))
    throw input_error(where(name) + ": expected " + type_name<T>() + " data, found another type");
  Handle space(H5Dget_space(ds.get()));
  int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> hd(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), hd.data(), nullptr);
  std::vector<std::size_t> d(hd.begin(), hd.end());
  if (!expect.dims.empty()) {
    bool ok = d.size() == expect.dims.size();
    for (std::size_t i = 0; ok && i < d.size(); ++i)
      if (expect.dims[i] >= 0 && static_cast<long long>(d[i]) != expect.dims[i]) ok = false;
    if (!ok)
      throw input_error(where(name) + ": expected shape " + expect_text(expect.dims) + ", found " + dims_text(d));
  }
  if (!expect.units.empty()) {
    std::string u = H5Aexists(ds.get(), "units") > 0 ? read_string_attr(ds.get(), "units", where(name)) : "";
    if (u != expect.units)
      throw input_error(where(name) + ": expected units '" + expect.units + "', found '" + u + "'");
  }
  const std::size_t total = checked_size(ds.get(), ftype.get(), d, file_, where(name));
  std::vector<T> out(total);
  if (total > 0 && H5Dread(ds.get(), mem_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    throw input_error(where(name) + ": cannot read dataset (corrupt, or a type that does not convert to " +
                      type_name<T>() + "): " + last_reason());
  if (expect.range.checked) {
    const std::size_t row = d.empty() || d[0] == 0 ? 1 : total / d[0];
    for (std::size_t i = 0; i < total; ++i) {
      const double v = static_cast<double>(out[i]);
      if (expect.range.allows(v)) continue;
      std::string at = "row " + std::to_string(i / row) + (row > 1 ? ", column " + std::to_string(i % row) : "");
      expect.range.check(v, where(name) + ": " + at);
    }
  }
  if (dims_out) *dims_out = d;
  return out;
}

std::vector<std::string> Group::read_strings(const std::string& name) const {
  if (!has(name)) throw input_error(where(name) + ": missing dataset");
  Handle ds(H5Dopen2(id(), name.c_str(), H5P_DEFAULT));
  if (!ds.valid()) throw input_error(where(name) + ": cannot open as a dataset (not one, or corrupt): " + last_reason());
  Handle ftype(H5Dget_type(ds.get()));
  if (H5Tget_class(ftype.get()) != H5T_STRING)
    throw input_error(where(name) + ": expected a dataset of strings");
  Handle space(H5Dget_space(ds.get()));
  hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0) throw input_error(where(name) + ": cannot read dataset");
  checked_size(ds.get(), ftype.get(), {static_cast<std::size_t>(n)}, file_, where(name));
  if (H5Tis_variable_str(ftype.get()) <= 0) {  // fixed length (what we write)
    const std::size_t width = std::max<std::size_t>(H5Tget_size(ftype.get()), 1);
    std::string buf(static_cast<std::size_t>(n) * width, '\0');
    if (n > 0 && H5Dread(ds.get(), ftype.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
      throw input_error(where(name) + ": cannot read dataset (corrupt file?): " + last_reason());
    std::vector<std::string> out;
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
      std::string v = buf.substr(i * width, width);
      v.erase(std::find(v.begin(), v.end(), '\0'), v.end());
      out.push_back(std::move(v));
    }
    return out;
  }
  std::vector<char*> p(static_cast<std::size_t>(n), nullptr);
  Handle type = string_type();
  if (n > 0 && H5Dread(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()) < 0)
    throw input_error(where(name) + ": cannot read dataset");
  std::vector<std::string> out;
  for (char* s : p) {
    out.emplace_back(s ? s : "");
    if (s) H5free_memory(s);
  }
  return out;
}

bool Group::has_attr(const std::string& name) const { return H5Aexists(id(), name.c_str()) > 0; }

void Group::set_attr(const std::string& name, const std::string& value) const {
  write_string_attr(id(), name, value, where(""));
}

namespace {
template <class T>
void write_num_attr(hid_t obj, const std::string& name, const T* v, hsize_t n, hid_t type, const std::string& where) {
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  Handle space(n == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr));
  Handle a(H5Acreate2(obj, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT));
  if (!a.valid() || H5Awrite(a.get(), type, v) < 0)
    throw output_error(where + ": cannot write attribute '" + name + "'");
}
template <class T>
std::vector<T> read_num_attr(hid_t obj, const std::string& name, hid_t type, const std::string& where) {
  Handle a(H5Aopen(obj, name.c_str(), H5P_DEFAULT));
  if (!a.valid()) throw input_error(where + ": missing attribute '" + name + "'");
  Handle ftype(H5Aget_type(a.get()));
  H5T_class_t cls = H5Tget_class(ftype.get());
  if (cls != H5T_FLOAT && cls != H5T_INTEGER)
    throw input_error(where + ": attribute '" + name + "' is not a number");
  Handle space(H5Aget_space(a.get()));
  hssize_t n = H5Sget_simple_extent_npoints(space.get());
  std::vector<T> v(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
  if (n > 0 && H5Aread(a.get(), type, v.data()) < 0)
    throw input_error(where + ": cannot read attribute '" + name + "'");
  return v;
}
}  // namespace

void Group::set_attr(const std::string& name, double value) const {
  write_num_attr(id(), name, &value, 1, H5T_NATIVE_DOUBLE, where(""));
}
void Group::set_attr(const std::string& name, long long value) const {
  std::int64_t v = value;
  write_num_attr(id(), name, &v, 1, H5T_NATIVE_INT64, where(""));
}
void Group::set_attr(const std::string& name, const std::vector<double>& value) const {
  if (value.empty()) throw Error(ExitCode::internal, where("") + ": empty attribute '" + name + "'");
  if (H5Aexists(id(), name.c_str()) > 0) H5Adelete(id(), name.c_str());
  hsize_t n = value.size();
  Handle space(H5Screate_simple(1, &n, nullptr));
  Handle a(H5Acreate2(id(), name.c_str(), H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT, H5P_DEFAULT));
  if (!a.valid() || H5Awrite(a.get(), H5T_NATIVE_DOUBLE, value.data()) < 0)
    throw output_error(where("") + ": cannot write attribute '" + name + "'");
}
std::string Group::attr_string(const std::string& name) const { return read_string_attr(id(), name, where("")); }
double Group::attr_double(const std::string& name) const {
  auto v = read_num_attr<double>(id(), name, H5T_NATIVE_DOUBLE, where(""));
  if (v.size() != 1) throw input_error(where("") + ": attribute '" + name + "' is not a scalar");
  return v[0];
}
long long Group::attr_int(const std::string& name) const {
  auto v = read_num_attr<std::int64_t>(id(), name, H5T_NATIVE_INT64, where(""));
  if (v.size() != 1) throw input_error(where("") + ": attribute '" + name + "' is not a scalar");
  return v[0];
}
std::vector<double> Group::attr_doubles(const std::string& name) const {
  return read_num_attr<double>(id(), name, H5T_NATIVE_DOUBLE, where(""));
}

namespace {
// For the files we write: closing the file closes whatever is still open in it
// (so that the close, and its flush, happen there and are checked).
Handle write_access() {
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG);
  // The v1.10 format: checksums on the superblock and every object header.
  H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_V110);
  return fapl;
}
}  // namespace

File& File::operator=(File&& o) noexcept {
  if (this != &o) {
    finish();
    Group::operator=(std::move(o));
    file_handle_ = std::move(o.file_handle_);
    writing_ = o.writing_;
  }
  return *this;
}

void File::finish() noexcept {
  if (!file_handle_.valid()) return;
  h_.close();
  const hid_t id = file_handle_.release();
  if (H5Fclose(id) < 0) {
    close_failed = true;
    if (!writing_) return;
    const std::string why = last_reason();
    std::lock_guard<std::mutex> g(failures_mutex);
    write_failures()[file_] = why;
  }
}

void File::close() {
  if (!file_handle_.valid()) return;
  h_.close();
  const hid_t id = file_handle_.release();
  if (H5Fclose(id) < 0) {
    close_failed = true;
    if (writing_) throw output_error("file '" + file_ + "': cannot write: " + last_reason());
  }
}

std::string take_write_failure(const std::string& path) {
  std::lock_guard<std::mutex> g(failures_mutex);
  auto it = write_failures().find(path);
  if (it == write_failures().end()) return {};
  std::string why = it->second;
  write_failures().erase(it);
  return why;
}

bool is_open(const std::string& path) {
  if (close_failed) return false;  // the failure itself is reported (take_write_failure)
  const ssize_t n = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_FILE);
  if (n <= 0) return false;
  std::vector<hid_t> ids(static_cast<std::size_t>(n));
  const ssize_t m = H5Fget_obj_ids(H5F_OBJ_ALL, H5F_OBJ_FILE, ids.size(), ids.data());
  for (ssize_t i = 0; i < m; ++i) {
    const ssize_t len = H5Fget_name(ids[static_cast<std::size_t>(i)], nullptr, 0);
    if (len < 0) continue;
    std::string name(static_cast<std::size_t>(len) + 1, '\0');
    H5Fget_name(ids[static_cast<std::size_t>(i)], name.data(), name.size());
    name.resize(static_cast<std::size_t>(len));
    if (name == path) return true;
  }
  return false;
}

bool close_everything() noexcept {
  if (close_failed) return false;
  for (unsigned types : {H5F_OBJ_FILE, H5F_OBJ_DATASET | H5F_OBJ_GROUP | H5F_OBJ_DATATYPE | H5F_OBJ_ATTR}) {
    const ssize_t n = H5Fget_obj_count(H5F_OBJ_ALL, types);
    if (n <= 0) continue;
    std::vector<hid_t> ids(static_cast<std::size_t>(n));
    const ssize_t m = H5Fget_obj_ids(H5F_OBJ_ALL, types, ids.size(), ids.data());
    for (ssize_t i = 0; i < m; ++i) {
      const hid_t id = ids[static_cast<std::size_t>(i)];
      if (H5Iget_type(id) == H5I_FILE) H5Fclose(id);
      else H5Oclose(id);
    }
  }
  H5Eclear2(H5E_DEFAULT);
  return !close_failed;
}

File File::create(const std::string& path) {
  Handle fapl = write_access();
  Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()));
  if (!f.valid()) throw output_error("file '" + path + "': cannot create: " + last_reason());
  Handle root(H5Gopen2(f.get(), "/", H5P_DEFAULT));
  File out(std::move(root), path, "/");
  out.file_handle_ = std::move(f);
  out.writing_ = true;
  return out;
}

bool File::is_hdf5(const std::string& path) { return H5Fis_hdf5(path.c_str()) > 0; }

File File::open_read(const std::string& path) {
  if (!std::filesystem::exists(path)) throw input_error("file '" + path + "': does not exist");
  if (!is_hdf5(path)) throw input_error("file '" + path + "': not an HDF5 file (or unreadable)");
  Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  if (!f.valid()) throw input_error("file '" + path + "': cannot open for reading (corrupt?): " + last_reason());
  Handle root(H5Gopen2(f.get(), "/", H5P_DEFAULT));
  File out(std::move(root), path, "/");
  out.file_handle_ = std::move(f);
  return out;
}

File File::open_rw(const std::string& path) {
  Handle fapl = write_access();
  Handle f(H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl.get()));
  if (!f.valid()) throw output_error("file '" + path + "': cannot open for writing");
  Handle root(H5Gopen2(f.get(), "/", H5P_DEFAULT));
  File out(std::move(root), path, "/");
  out.file_handle_ = std::move(f);
  out.writing_ = true;
  return out;
}

void File::set_schema(const std::string& schema, int version) const {
  set_attr("schema", schema);
  set_attr("schema_version", static_cast<long long>(version));
}

void File::check_schema(const std::string& schema, int version) const {
  if (!has_attr("schema"))
    throw input_error("file '" + file_ + "': no 'schema' attribute; expected a '" + schema + "' file");
  std::string found = attr_string("schema");
  if (found != schema)
    throw input_error("file '" + file_ + "': schema is '" + found + "', expected '" + schema + "'");
  if (!has_attr("schema_version"))
    throw input_error("file '" + file_ + "': no 'schema_version' attribute");
  long long v = attr_int("schema_version");
  if (v != version)
    throw input_error("file '" + file_ + "': schema '" + schema + "' version " + std::to_string(v) +
                      ", this program reads version " + std::to_string(version));
}

void File::flush() const {
  if (H5Fflush(id(), H5F_SCOPE_GLOBAL) < 0) throw output_error("file '" + file_ + "': cannot write: " + last_reason());
}

#define FRAG_H5_INSTANTIATE(T)                                                                          \
  template void Group::write<T>(const std::string&, std::span<const T>, const std::vector<std::size_t>&, \
                                const std::string&, WriteOptions) const;                               \
  template std::vector<T> Group::read<T>(const std::string&, const Expect&, std::vector<std::size_t>*) const;
FRAG_H5_INSTANTIATE(double)
FRAG_H5_INSTANTIATE(float)
FRAG_H5_INSTANTIATE(std::int32_t)
FRAG_H5_INSTANTIATE(std::int64_t)
FRAG_H5_INSTANTIATE(std::uint8_t)
FRAG_H5_INSTANTIATE(std::uint32_t)
#undef FRAG_H5_INSTANTIATE

}  // namespace frag::h5
