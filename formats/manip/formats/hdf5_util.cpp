#include "manip/formats/hdf5_util.hpp"

#include "manip/error.hpp"

namespace manip::formats::h5 {

namespace {

// Largest dataset we read (doubles): guards allocation against corrupt or hostile dimensions.
constexpr hsize_t kMaxElements = hsize_t{1} << 28;

// A variable-length string type of character set `cset` (HDF5 converts between strings of one set only).
Handle variable_string_type(H5T_cset_t cset) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), cset);
  return type;
}

[[noreturn]] void fail(const std::string& where, const char* name, const std::string& expectation) {
  throw FileError(where + ": attribute '" + name + "': " + expectation);
}

// Opens attribute `name` and checks its type class; an invalid handle if absent.
Handle open_attribute(hid_t loc, const char* name, H5T_class_t type_class, const std::string& where,
                      const char* expectation) {
  const htri_t exists = H5Aexists(loc, name);
  if (exists < 0) fail(where, name, "cannot be read");
  if (exists == 0) return {};
  Handle attr(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
  if (!attr.valid()) fail(where, name, "cannot be read");
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (!type.valid() || H5Tget_class(type.get()) != type_class) fail(where, name, expectation);
  return attr;
}

hssize_t point_count(hid_t attr) {
  Handle space(H5Aget_space(attr), H5Sclose);
  return space.valid() ? H5Sget_simple_extent_npoints(space.get()) : -1;
}

Handle scalar_or_vector_space(std::size_t n, bool scalar) {
  if (scalar) return {H5Screate(H5S_SCALAR), H5Sclose};
  const hsize_t dims[1] = {n};
  return {H5Screate_simple(1, dims, nullptr), H5Sclose};
}

bool write_attribute(hid_t loc, const char* name, hid_t file_type, hid_t mem_type, hid_t space,
                     const void* data) {
  if (H5Aexists(loc, name) > 0 && H5Adelete(loc, name) < 0) return false;
  Handle attr(H5Acreate2(loc, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  return attr.valid() && H5Awrite(attr.get(), mem_type, data) >= 0;
}

}  // namespace

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = -1;
  }
  return *this;
}

bool Handle::reset() {
  const bool ok = id_ < 0 || close_ == nullptr || close_(id_) >= 0;
  id_ = -1;
  return ok;
}

void silence_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

std::optional<std::vector<std::string>> read_strings(hid_t loc, const char* name, const std::string& where) {
  const Handle attr = open_attribute(loc, name, H5T_STRING, where, "expected text");
  if (!attr.valid()) return std::nullopt;
  const hssize_t n = point_count(attr.get());
  if (n < 0 || static_cast<hsize_t>(n) > kMaxElements) fail(where, name, "cannot be read");
  Handle file_type(H5Aget_type(attr.get()), H5Tclose);
  const H5T_cset_t cset = file_type.valid() ? H5Tget_cset(file_type.get()) : H5T_CSET_ERROR;
  if (cset == H5T_CSET_ERROR) fail(where, name, "cannot be read");
  std::vector<std::string> out;
  if (H5Tis_variable_str(file_type.get()) > 0) {
    const Handle type = variable_string_type(cset);
    std::vector<char*> buffer(static_cast<std::size_t>(n), nullptr);
    const bool ok = H5Aread(attr.get(), type.get(), buffer.data()) >= 0;
    for (char* s : buffer) {
      out.emplace_back(s != nullptr ? s : "");
      H5free_memory(s);
    }
    if (!ok) fail(where, name, "cannot be read");
  } else {
    // Fixed-length: read the bytes as stored (the file's own type, so a value filling its whole size
    // keeps its last character), then drop the padding: everything from the first NUL, and for
    // space-padded strings the trailing spaces.
    const std::size_t size = H5Tget_size(file_type.get());
    const bool space_padded = H5Tget_strpad(file_type.get()) == H5T_STR_SPACEPAD;
    std::vector<char> buffer(size * static_cast<std::size_t>(n));
    if (H5Aread(attr.get(), file_type.get(), buffer.data()) < 0) fail(where, name, "cannot be read");
    for (hssize_t i = 0; i < n; ++i) {
      const char* begin = buffer.data() + static_cast<std::size_t>(i) * size;
      std::size_t length = 0;
      while (length < size && begin[length] != '\0') ++length;
      while (space_padded && length > 0 && begin[length - 1] == ' ') --length;
      out.emplace_back(begin, length);
    }
  }
  return out;
}

std::optional<std::string> read_string(hid_t loc, const char* name, const std::string& where) {
  auto values = read_strings(loc, name, where);
  if (!values) return std::nullopt;
  if (values->size() != 1) fail(where, name, "expected a single text value");
  return values->front();
}

std::optional<std::vector<std::int64_t>> read_ints(hid_t loc, const char* name, const std::string& where) {
  const Handle attr = open_attribute(loc, name, H5T_INTEGER, where, "expected integers");
  if (!attr.valid()) return std::nullopt;
  const hssize_t n = point_count(attr.get());
  if (n < 0 || static_cast<hsize_t>(n) > kMaxElements) fail(where, name, "cannot be read");
  std::vector<std::int64_t> out(static_cast<std::size_t>(n));
  if (H5Aread(attr.get(), H5T_NATIVE_INT64, out.data()) < 0) fail(where, name, "cannot be read");
  return out;
}

bool write_string(hid_t loc, const char* name, const std::string& value) {
  const Handle type = variable_string_type(H5T_CSET_UTF8);
  const Handle space = scalar_or_vector_space(1, true);
  const char* data = value.c_str();
  return write_attribute(loc, name, type.get(), type.get(), space.get(), &data);
}

bool write_strings(hid_t loc, const char* name, const std::vector<std::string>& values) {
  const Handle type = variable_string_type(H5T_CSET_UTF8);
  const Handle space = scalar_or_vector_space(values.size(), false);
  std::vector<const char*> data;
  for (const auto& v : values) data.push_back(v.c_str());
  return write_attribute(loc, name, type.get(), type.get(), space.get(), data.data());
}

bool write_ints(hid_t loc, const char* name, const std::vector<std::int64_t>& values, bool scalar) {
  const Handle space = scalar_or_vector_space(values.size(), scalar);
  return write_attribute(loc, name, H5T_STD_I64LE, H5T_NATIVE_INT64, space.get(), values.data());
}

std::optional<std::vector<std::string>> members(hid_t group) {
  H5G_info_t info;
  if (H5Gget_info(group, &info) < 0) return std::nullopt;
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t size =
        H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (size < 0) return std::nullopt;
    std::string name(static_cast<std::size_t>(size) + 1, '\0');
    if (H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(), H5P_DEFAULT) <
        0) {
      return std::nullopt;
    }
    name.resize(static_cast<std::size_t>(size));
    names.push_back(std::move(name));
  }
  return names;
}

Array read_array(hid_t loc, const std::string& name, const std::string& where) {
  Handle dataset(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!dataset.valid()) throw FileError(where + ": expected a dataset");
  Handle type(H5Dget_type(dataset.get()), H5Tclose);
  if (!type.valid() || H5Tget_class(type.get()) != H5T_FLOAT) {
    throw FileError(where + ": expected floating-point numbers");
  }
  Handle space(H5Dget_space(dataset.get()), H5Sclose);
  const int rank = space.valid() ? H5Sget_simple_extent_ndims(space.get()) : -1;
  if (rank < 0) throw FileError(where + ": cannot read the shape (truncated or corrupt file)");
  Array array;
  array.dims.resize(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), array.dims.data(), nullptr);
  hsize_t count = 1;
  for (const hsize_t d : array.dims) {
    if (d != 0 && count > kMaxElements / d) throw FileError(where + ": dataset too large");
    count *= d;
  }
  array.values.resize(count);
  if (count > 0 &&
      H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, array.values.data()) < 0) {
    throw FileError(where + ": cannot read the values (truncated or corrupt file)");
  }
  array.units = read_string(dataset.get(), "units", where);
  return array;
}

bool write_array(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims, const double* values,
                 const std::string& units) {
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  if (!space.valid()) return false;
  Handle dataset(
      H5Dcreate2(loc, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose);
  return dataset.valid() &&
         H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values) >= 0 &&
         (units.empty() || write_string(dataset.get(), "units", units));
}

}  // namespace manip::formats::h5
