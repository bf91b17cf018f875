#include "edmd/h5md_reader.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <limits>
#include <system_error>
#include <type_traits>

#include "edmd/error.hpp"
#include "h5_handle.hpp"

namespace edmd::io {

using detail::Handle;

struct H5Reader::Impl {
  Handle file;
};

namespace {

struct Shape {
  std::vector<std::size_t> dims;  // {} for a scalar dataspace
  std::size_t n = 0;
};

const char* class_name(H5T_class_t c) {
  switch (c) {
    case H5T_INTEGER: return "integer";
    case H5T_FLOAT: return "float";
    case H5T_STRING: return "string";
    case H5T_COMPOUND: return "compound";
    case H5T_ENUM: return "enum";
    case H5T_ARRAY: return "array";
    case H5T_VLEN: return "vlen";
    case H5T_OPAQUE: return "opaque";
    case H5T_BITFIELD: return "bitfield";
    case H5T_REFERENCE: return "reference";
    case H5T_TIME: return "time";
    default: return "unknown";
  }
}

// Datasets and attributes are read the same way; only the HDF5 calls differ.
struct Source {
  hid_t id;
  bool is_attr;
  Handle type() const { return {is_attr ? H5Aget_type(id) : H5Dget_type(id), H5Tclose}; }
  Handle space() const { return {is_attr ? H5Aget_space(id) : H5Dget_space(id), H5Sclose}; }
  herr_t read(hid_t mem_type, void* buf) const {
    return is_attr ? H5Aread(id, mem_type, buf) : H5Dread(id, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
  }
};

class Context {
 public:
  Context(const std::filesystem::path& file, std::string object) : file_(file.string()), object_(std::move(object)) {}
  [[noreturn]] void fail(const std::string& what) const { throw IoError(file_ + ": " + object_ + ": " + what); }

  Shape shape(const Source& src) const {
    Handle space = src.space();
    if (!space.valid()) fail("cannot read dataspace");
    Shape s;
    switch (H5Sget_simple_extent_type(space.get())) {
      case H5S_SCALAR: s.n = 1; return s;
      case H5S_NULL: s.dims = {0}; return s;
      case H5S_SIMPLE: break;
      default: fail("cannot read dataspace");
    }
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0) fail("cannot read dataspace");
    std::vector<hsize_t> h(static_cast<std::size_t>(rank));
    if (rank > 0 && H5Sget_simple_extent_dims(space.get(), h.data(), nullptr) < 0) fail("cannot read dataspace");
    s.dims.assign(h.begin(), h.end());
    s.n = 1;
    for (std::size_t d : s.dims) s.n *= d;
    return s;
  }

  // Integers are read at full 64-bit width and narrowed here, because HDF5 clamps out-of-range
  // values silently (and H5Aread offers no way to make it complain): a step counter read back
  // wrong would be worse than an error.
  template <class T>
  std::vector<T> numbers(const Source& src, std::vector<std::size_t>* dims) const {
    Handle t = src.type();
    if (!t.valid()) fail("cannot read datatype");
    const H5T_class_t c = H5Tget_class(t.get());
    if constexpr (std::is_same_v<T, double>) {
      if (c != H5T_FLOAT && c != H5T_INTEGER) fail(std::string("stored as ") + class_name(c) + ", not a number");
    } else {
      if (c != H5T_INTEGER) fail(std::string("stored as ") + class_name(c) + ", not an integer");
    }
    const Shape s = shape(src);
    if (dims != nullptr) *dims = s.dims;
    std::vector<T> out(s.n);
    if (s.n == 0) return out;  // nothing to read, and data() may be null

    if (c == H5T_FLOAT) {
      if (src.read(H5T_NATIVE_DOUBLE, out.data()) < 0) fail("cannot read values");
      return out;
    }
    const H5T_sign_t sign = H5Tget_sign(t.get());
    if (sign == H5T_SGN_ERROR) fail("cannot read datatype");
    if (sign == H5T_SGN_NONE) {
      std::vector<std::uint64_t> raw(s.n);
      if (src.read(H5T_NATIVE_UINT64, raw.data()) < 0) fail("cannot read values");
      for (std::size_t i = 0; i < s.n; ++i) {
        if (raw[i] > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
          fail("value " + std::to_string(raw[i]) + " does not fit in int64");
        out[i] = exact<T>(static_cast<std::int64_t>(raw[i]));
      }
      return out;
    }
    if constexpr (std::is_same_v<T, std::int64_t>) {
      if (src.read(H5T_NATIVE_INT64, out.data()) < 0) fail("cannot read values");
    } else {
      std::vector<std::int64_t> raw(s.n);
      if (src.read(H5T_NATIVE_INT64, raw.data()) < 0) fail("cannot read values");
      for (std::size_t i = 0; i < s.n; ++i) out[i] = exact<T>(raw[i]);
    }
    return out;
  }

  template <class T>
  T exact(std::int64_t v) const {
    if constexpr (std::is_same_v<T, double>) {
      const auto d = static_cast<double>(v);
      // 2^63 itself is out of int64 range, so the round trip check must not cast it back.
      if (d >= 9223372036854775808.0 || static_cast<std::int64_t>(d) != v)
        fail("integer " + std::to_string(v) + " is not exactly representable as double");
      return d;
    } else {
      return v;
    }
  }

  template <class T>
  T single_number(const Source& src) const {
    const std::vector<T> v = numbers<T>(src, nullptr);
    if (v.size() != 1) fail("expected one value, found " + std::to_string(v.size()));
    return v[0];
  }

  std::string string(const Source& src) const {
    Handle t = src.type();
    if (!t.valid()) fail("cannot read datatype");
    const H5T_class_t c = H5Tget_class(t.get());
    if (c != H5T_STRING) fail(std::string("stored as ") + class_name(c) + ", not a string");
    const Shape s = shape(src);
    if (s.n != 1) fail("expected one string, found " + std::to_string(s.n));
    const htri_t variable = H5Tis_variable_str(t.get());
    if (variable < 0) fail("cannot read datatype");

    // The memory type keeps the stored character set, so HDF5 is never asked to convert between
    // ASCII and UTF-8 (which it does not support); the bytes come back unchanged either way.
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    if (!mem.valid() || H5Tset_cset(mem.get(), H5Tget_cset(t.get())) < 0) fail("cannot set up string type");
    if (variable > 0) {
      if (H5Tset_size(mem.get(), H5T_VARIABLE) < 0) fail("cannot set up string type");
      char* p = nullptr;
      if (src.read(mem.get(), &p) < 0) fail("cannot read string");
      std::string out = p != nullptr ? std::string(p) : std::string();
      Handle space = src.space();
      if (p != nullptr) H5Dvlen_reclaim(mem.get(), space.get(), H5P_DEFAULT, &p);
      return out;
    }
    const std::size_t size = H5Tget_size(t.get());
    if (size == 0) fail("cannot read datatype");
    if (H5Tset_size(mem.get(), size) < 0 || H5Tset_strpad(mem.get(), H5T_STR_NULLPAD) < 0)
      fail("cannot set up string type");
    std::string out(size, '\0');
    if (src.read(mem.get(), out.data()) < 0) fail("cannot read string");
    // HDF5 has already replaced space padding by NULs in the conversion to NULLPAD.
    out.resize(std::min(out.find('\0'), out.size()));
    return out;
  }

 private:
  std::string file_;
  std::string object_;
};

// H5Lexists fails, rather than answering false, when an intermediate group is missing, so the
// path is checked one component at a time.
htri_t object_exists(hid_t file, const std::string& path) {
  if (path.empty()) return 0;
  std::string prefix;
  std::size_t pos = 0;
  while (pos < path.size()) {
    const std::size_t next = path.find('/', pos);
    const std::size_t end = next == std::string::npos ? path.size() : next;
    if (end > pos) {
      if (!prefix.empty() || path.front() == '/') prefix += '/';
      prefix.append(path, pos, end - pos);
      const htri_t r = H5Lexists(file, prefix.c_str(), H5P_DEFAULT);
      if (r <= 0) return r;
    }
    pos = end + 1;
  }
  if (prefix.empty()) return 1;  // "/" (or "//"): the root group
  return H5Oexists_by_name(file, prefix.c_str(), H5P_DEFAULT);
}

herr_t collect_name(hid_t /*group*/, const char* name, const H5L_info_t* /*info*/, void* op_data) noexcept {
  try {
    static_cast<std::vector<std::string>*>(op_data)->emplace_back(name);
    return 0;
  } catch (...) {
    return -1;  // an exception must not cross HDF5's C frames
  }
}

}  // namespace

H5Reader::H5Reader(std::filesystem::path path) : path_(std::move(path)), impl_(std::make_unique<Impl>()) {
  detail::silence_hdf5_errors();
  const std::string name = path_.string();
  std::error_code ec;
  const auto status = std::filesystem::status(path_, ec);
  if (!std::filesystem::exists(status)) throw IoError(name + ": no such file");
  if (std::filesystem::is_directory(status)) throw IoError(name + ": is a directory, not a run file");
  // Reported separately because HDF5 would only say "not HDF5" for a permission problem.
  const int fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    throw IoError(name + ": cannot open: " + std::error_code(err, std::generic_category()).message());
  }
  ::close(fd);

  if (H5Fis_hdf5(path_.c_str()) <= 0) throw IoError(name + ": not a readable HDF5 file");
  Handle fapl = detail::file_access_plist(false);
  impl_->file = Handle(H5Fopen(path_.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose);
  if (!impl_->file.valid()) throw IoError(name + ": not a readable HDF5 file");

  const hid_t file = impl_->file.get();
  const htri_t has_h5md = object_exists(file, "/h5md");
  if (has_h5md < 0) throw IoError(name + ": not a readable HDF5 file");
  if (has_h5md == 0) throw IoError(name + ": not an edmd run file (no /h5md group)");
  if (object_exists(file, "/h5md/creator") <= 0) throw IoError(name + ": not an edmd run file (no /h5md/creator)");
  std::string creator;
  try {
    creator = attr_string("/h5md/creator", "name");
  } catch (const IoError&) {
    throw IoError(name + ": not an edmd run file (no readable /h5md/creator name)");
  }
  if (creator != "edmd") throw IoError(name + ": not an edmd run file (created by '" + creator + "')");
}

H5Reader::~H5Reader() = default;
H5Reader::H5Reader(H5Reader&&) noexcept = default;
H5Reader& H5Reader::operator=(H5Reader&&) noexcept = default;

const std::filesystem::path& H5Reader::path() const { return path_; }

namespace {

// A template only because H5Reader::Impl is private and cannot be named here.
template <class ImplPtr>
hid_t open_file(const ImplPtr& impl, const Context& ctx) {
  detail::silence_hdf5_errors();
  if (!impl || !impl->file.valid()) ctx.fail("reader has been moved from");
  return impl->file.get();
}

Handle open_object(hid_t file, const std::string& path, const Context& ctx) {
  const htri_t e = object_exists(file, path);
  if (e < 0) ctx.fail("cannot look up object");
  if (e == 0) ctx.fail("no such object");
  Handle obj(H5Oopen(file, path.c_str(), H5P_DEFAULT), H5Oclose);
  if (!obj.valid()) ctx.fail("cannot open object");
  return obj;
}

Handle open_dataset(hid_t file, const std::string& path, const Context& ctx) {
  Handle obj = open_object(file, path, ctx);
  if (H5Iget_type(obj.get()) != H5I_DATASET) ctx.fail("not a dataset");
  return obj;
}

Handle open_attr(hid_t file, const std::string& object_path, const std::string& name, const Context& ctx) {
  Handle obj = open_object(file, object_path, ctx);
  const htri_t e = H5Aexists(obj.get(), name.c_str());
  if (e < 0) ctx.fail("cannot look up attribute");
  if (e == 0) ctx.fail("no such attribute");
  Handle attr(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!attr.valid()) ctx.fail("cannot open attribute");
  return attr;
}

std::string attr_label(const std::string& object_path, const std::string& name) {
  return object_path + " attribute '" + name + "'";
}

}  // namespace

bool H5Reader::exists(const std::string& path) const {
  const Context ctx(path_, path);
  const htri_t e = object_exists(open_file(impl_, ctx), path);
  if (e < 0) ctx.fail("cannot look up object");
  return e > 0;
}

std::vector<std::string> H5Reader::list(const std::string& group_path) const {
  const Context ctx(path_, group_path);
  Handle obj = open_object(open_file(impl_, ctx), group_path, ctx);
  if (H5Iget_type(obj.get()) != H5I_GROUP) ctx.fail("not a group");
  std::vector<std::string> names;
  hsize_t idx = 0;
  if (H5Literate(obj.get(), H5_INDEX_NAME, H5_ITER_NATIVE, &idx, collect_name, &names) < 0)
    ctx.fail("cannot list group");
  std::sort(names.begin(), names.end());
  return names;
}

double H5Reader::read_scalar(const std::string& path) const {
  const Context ctx(path_, path);
  Handle d = open_dataset(open_file(impl_, ctx), path, ctx);
  return ctx.single_number<double>(Source{d.get(), false});
}

std::string H5Reader::read_string(const std::string& path) const {
  const Context ctx(path_, path);
  Handle d = open_dataset(open_file(impl_, ctx), path, ctx);
  return ctx.string(Source{d.get(), false});
}

std::vector<double> H5Reader::read_doubles(const std::string& path, std::vector<std::size_t>* dims) const {
  const Context ctx(path_, path);
  Handle d = open_dataset(open_file(impl_, ctx), path, ctx);
  return ctx.numbers<double>(Source{d.get(), false}, dims);
}

std::vector<std::int64_t> H5Reader::read_ints(const std::string& path, std::vector<std::size_t>* dims) const {
  const Context ctx(path_, path);
  Handle d = open_dataset(open_file(impl_, ctx), path, ctx);
  return ctx.numbers<std::int64_t>(Source{d.get(), false}, dims);
}

bool H5Reader::has_attr(const std::string& object_path, const std::string& name) const {
  const Context ctx(path_, object_path);
  Handle obj = open_object(open_file(impl_, ctx), object_path, ctx);
  const htri_t e = H5Aexists(obj.get(), name.c_str());
  if (e < 0) Context(path_, attr_label(object_path, name)).fail("cannot look up attribute");
  return e > 0;
}

double H5Reader::attr_double(const std::string& object_path, const std::string& name) const {
  const Context ctx(path_, attr_label(object_path, name));
  Handle a = open_attr(open_file(impl_, ctx), object_path, name, ctx);
  return ctx.single_number<double>(Source{a.get(), true});
}

std::int64_t H5Reader::attr_int(const std::string& object_path, const std::string& name) const {
  const Context ctx(path_, attr_label(object_path, name));
  Handle a = open_attr(open_file(impl_, ctx), object_path, name, ctx);
  return ctx.single_number<std::int64_t>(Source{a.get(), true});
}

std::string H5Reader::attr_string(const std::string& object_path, const std::string& name) const {
  const Context ctx(path_, attr_label(object_path, name));
  Handle a = open_attr(open_file(impl_, ctx), object_path, name, ctx);
  return ctx.string(Source{a.get(), true});
}

std::vector<double> H5Reader::attr_doubles(const std::string& object_path, const std::string& name) const {
  const Context ctx(path_, attr_label(object_path, name));
  Handle a = open_attr(open_file(impl_, ctx), object_path, name, ctx);
  return ctx.numbers<double>(Source{a.get(), true}, nullptr);
}

std::vector<std::int64_t> H5Reader::attr_ints(const std::string& object_path, const std::string& name) const {
  const Context ctx(path_, attr_label(object_path, name));
  Handle a = open_attr(open_file(impl_, ctx), object_path, name, ctx);
  return ctx.numbers<std::int64_t>(Source{a.get(), true}, nullptr);
}

}  // namespace edmd::io
