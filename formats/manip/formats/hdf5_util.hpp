#pragma once
// Thin RAII and attribute/dataset helpers over the HDF5 C API, shared by the HDF5 readers and writers.
// Internal to manip_formats (the public headers expose no HDF5 types).

#include <hdf5.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace manip::formats::h5 {

/// Owns an HDF5 identifier and closes it with the matching H5?close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  /// Closes the identifier (if any); false if HDF5 reported a failure.
  bool reset();

 private:
  hid_t id_ = -1;
  Closer close_ = nullptr;
};

/// Turns off HDF5's own printing of its error stack; our errors say what went wrong.
void silence_errors();

/// A dataset read as doubles: its shape (row-major, first axis first), values and `units` attribute.
struct Array {
  std::vector<hsize_t> dims;
  std::vector<double> values;
  std::optional<std::string> units;
};

/// Attribute readers; nullopt if absent. On a wrong type or a read failure they throw FileError
/// "<where>: attribute '<name>': <expectation>", `where` naming the file and the object.
std::optional<std::string> read_string(hid_t loc, const char* name, const std::string& where);
std::optional<std::vector<std::string>> read_strings(hid_t loc, const char* name, const std::string& where);
std::optional<std::vector<std::int64_t>> read_ints(hid_t loc, const char* name, const std::string& where);

/// Attribute writers; return false on failure.
bool write_string(hid_t loc, const char* name, const std::string& value);
bool write_strings(hid_t loc, const char* name, const std::vector<std::string>& values);
bool write_ints(hid_t loc, const char* name, const std::vector<std::int64_t>& values, bool scalar);

/// Names of the links in a group, in name order; nullopt on failure.
std::optional<std::vector<std::string>> members(hid_t group);
/// Reads the floating-point dataset `name` as doubles; throws FileError "<where>: <expectation>".
Array read_array(hid_t loc, const std::string& name, const std::string& where);
/// Writes a float64 dataset of shape `dims` from row-major `values`, with a `units` attribute unless
/// `units` is empty; returns false on failure.
bool write_array(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims, const double* values,
                 const std::string& units = {});

}  // namespace manip::formats::h5
