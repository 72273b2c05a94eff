#pragma once
// HDF5 access for every program: RAII handles (no handle outlives its scope on
// any path, errors included), typed datasets and attributes, a `units`
// attribute on every dataset, and checks on read that name the file, the
// dataset and what was expected.
//
// Datasets are row-major; dims[0] is the entity count (nodes, elements, ...),
// further dims the components (3 for a vector, 6 for a symmetric tensor
// stored xx, yy, zz, xy, yz, zx). Every dataset is chunked along dims[0]
// with a Fletcher32 checksum of each chunk (large ones compressed too:
// shuffle + deflate); strings are stored fixed-length, so that they sit in
// the checksummed chunks and object headers, not in the unchecksummed global
// heap; files are written in the v1.10 format (H5F_LIBVER_V110), whose
// superblock and object headers carry checksums. A checksum that fails on
// read is an input error naming the file and the dataset or group (exit 3).
#include <hdf5.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "frag/range.h"

namespace frag::h5 {

// Owns one HDF5 identifier and closes it with the matching H5?close.
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_) { o.id_ = H5I_INVALID_HID; }
  Handle& operator=(Handle&& o) noexcept;
  ~Handle() { close(); }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void close();
  hid_t release() {  // gives up ownership
    hid_t id = id_;
    id_ = H5I_INVALID_HID;
    return id;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
};

// What a reader expects of a dataset: its rank and the sizes of the trailing
// dimensions (-1 = any), and its units ("" = not checked).
// And, for the values a reader uses, their range (frag/range.h): every value
// finite and within it, else a bad_input error naming the file, the dataset,
// the first bad row and the range. Default: not checked.
struct Expect {
  std::vector<long long> dims;  // e.g. {-1, 3}: any number of rows of 3; {} = any shape
  std::string units;            // e.g. "m"
  Range range = Range::any();   // e.g. Range::positive() for masses
};

struct WriteOptions {
  bool compress = true;  // chunk and deflate when the dataset is large enough to pay
};

// A group (the file's root group included). Carries the file name for messages.
class Group {
 public:
  Group() = default;
  Group(Handle h, std::string file, std::string path)
      : h_(std::move(h)), file_(std::move(file)), path_(std::move(path)) {}

  const std::string& file_name() const { return file_; }
  const std::string& path() const { return path_; }
  hid_t id() const { return h_.get(); }
  // "file 'x.h5', <what> '<path>/<name>'" for messages.
  std::string where(const std::string& name) const;

  bool has(const std::string& name) const;  // a link of that name exists (any depth)
  std::vector<std::string> children() const;
  Group create_group(const std::string& name) const;
  Group open_group(const std::string& name) const;  // bad_input error if missing
  Group require_group(const std::string& name) const { return has(name) ? open_group(name) : create_group(name); }

  // Datasets. T: double, float, int32_t, int64_t, uint8_t, uint32_t.
  template <class T>
  void write(const std::string& name, std::span<const T> data, const std::vector<std::size_t>& dims,
             const std::string& units, WriteOptions opt = {}) const;
  template <class T>
  void write(const std::string& name, const std::vector<T>& data, const std::string& units,
             WriteOptions opt = {}) const {
    write<T>(name, std::span<const T>(data), {data.size()}, units, opt);
  }
  template <class T>
  void write_rows(const std::string& name, const std::vector<T>& data, std::size_t cols,
                  const std::string& units, WriteOptions opt = {}) const {
    write<T>(name, std::span<const T>(data), {data.size() / cols, cols}, units, opt);
  }
  void write_strings(const std::string& name, const std::vector<std::string>& values) const;

  // Reads a whole dataset; checks shape, units and values against `expect`; returns
  // the dims through `dims_out` if given. Errors name the file and dataset. The
  // declared size is checked against the file's own size before anything is
  // allocated (a dataset cannot hold more than the file, allowing for compression).
  template <class T>
  std::vector<T> read(const std::string& name, const Expect& expect = {},
                      std::vector<std::size_t>* dims_out = nullptr) const;
  std::vector<std::string> read_strings(const std::string& name) const;
  std::vector<std::size_t> dims(const std::string& name) const;
  std::string units(const std::string& name) const;  // "" if the dataset has none

  // Attributes of this group.
  bool has_attr(const std::string& name) const;
  void set_attr(const std::string& name, const std::string& value) const;
  void set_attr(const std::string& name, const char* value) const { set_attr(name, std::string(value)); }
  void set_attr(const std::string& name, double value) const;
  void set_attr(const std::string& name, long long value) const;
  void set_attr(const std::string& name, int value) const { set_attr(name, static_cast<long long>(value)); }
  void set_attr(const std::string& name, const std::vector<double>& value) const;
  std::string attr_string(const std::string& name) const;
  double attr_double(const std::string& name) const;
  long long attr_int(const std::string& name) const;
  std::vector<double> attr_doubles(const std::string& name) const;

 protected:
  Handle h_;
  std::string file_;
  std::string path_;
};

// A file. Create truncates (use frag::AtomicOutput for outputs: it writes to a
// temporary name and renames on success). open_read never modifies the file.
//
// A file made by create() or open_rw() is closed by close() (output error
// naming the file and the system's reason if the flush in it fails: disk
// full, file size limit) or, unchecked by the caller, by the destructor,
// which then records a failure for take_write_failure(): AtomicOutput::commit
// asks for it, so a failed close never reaches the final name either way.
class File : public Group {
 public:
  File() = default;
  File(File&&) noexcept = default;
  File& operator=(File&& o) noexcept;
  ~File() { finish(); }
  void close();

  static File create(const std::string& path);
  static File open_read(const std::string& path);  // bad_input error if unreadable or not HDF5
  static bool is_hdf5(const std::string& path);    // a readable HDF5 file (H5Fis_hdf5), without opening it
  static File open_rw(const std::string& path);    // for checkpoints only

  // Root attributes `schema` and `schema_version`.
  void set_schema(const std::string& schema, int version) const;
  // Fails with a message naming the file, the schema found and the one expected.
  void check_schema(const std::string& schema, int version) const;
  void flush() const;  // output error (naming the file) if it fails

 private:
  using Group::Group;
  void finish() noexcept;
  Handle file_handle_;  // the file itself; closed after the root group
  bool writing_ = false;
};

// The reason writing the HDF5 file `path` failed in a close that nobody could
// check (File's destructor), and forgets it; "" if none did.
std::string take_write_failure(const std::string& path);
// Whether this process has the HDF5 file `path` open.
bool is_open(const std::string& path);
// Closes every HDF5 object still open (files first); false, touching
// nothing, when a file's close failed before (a full disk: the library then
// holds a half-closed file that must not be closed again, so the library is
// not closed either; it registers no exit handler, see h5.cpp).
bool close_everything() noexcept;

}  // namespace frag::h5
