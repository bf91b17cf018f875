#include "edmd/h5md_writer.hpp"

#include <fcntl.h>
#include <signal.h>  // NOLINT(modernize-deprecated-headers): ::kill is POSIX, in <signal.h> only
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string_view>
#include <system_error>
#include <type_traits>

#include "edmd/error.hpp"
#include "h5_handle.hpp"

namespace edmd::io {

using detail::Handle;

namespace {

// Chunking only pays off (and compression only matters) for the big per-particle arrays.
constexpr std::size_t kChunkThreshold = std::size_t{64} * 1024;
constexpr std::size_t kChunkElements = std::size_t{64} * 1024;

std::string errno_text(int err) { return std::error_code(err, std::generic_category()).message(); }

std::string dims_text(const std::vector<std::size_t>& dims) {
  std::string s = "[";
  for (std::size_t i = 0; i < dims.size(); ++i) {
    if (i != 0) s += ", ";
    s += std::to_string(dims[i]);
  }
  return s + "]";
}

// fsync on a read-only descriptor is enough on Linux: it flushes the inode's dirty pages,
// whoever wrote them.
int fsync_path(const std::filesystem::path& p, bool directory) {
  int flags = O_RDONLY | O_CLOEXEC;
  if (directory) flags |= O_DIRECTORY;
  const int fd = ::open(p.c_str(), flags);
  if (fd < 0) return errno;
  int err = 0;
  if (::fsync(fd) != 0) err = errno;
  ::close(fd);
  return err;
}

// Temporary files "<name>.tmp.<pid>" of writers that were killed (SIGKILL, power loss): their
// process no longer exists. Those of live processes (a concurrent writer) are left alone.
void remove_stale_temporaries(const std::filesystem::path& final_path) {
  std::error_code ec;
  const auto dir = final_path.parent_path().empty() ? std::filesystem::path(".") : final_path.parent_path();
  const std::string prefix = final_path.filename().string() + ".tmp.";
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string f = entry.path().filename().string();
    if (f.size() <= prefix.size() || f.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string pid_text = f.substr(prefix.size());
    if (pid_text.find_first_not_of("0123456789") != std::string::npos || pid_text.size() > 9) continue;
    const auto pid = static_cast<pid_t>(std::stol(pid_text));
    if (pid > 0 && ::kill(pid, 0) != 0 && errno == ESRCH) std::filesystem::remove(entry.path(), ec);
  }
}

std::filesystem::path directory_of(const std::filesystem::path& p) {
  auto dir = p.parent_path();
  return dir.empty() ? std::filesystem::path(".") : dir;
}

Handle simple_space(const std::vector<std::size_t>& dims) {
  if (dims.empty()) return {H5Screate(H5S_SCALAR), H5Sclose};
  std::vector<hsize_t> h(dims.begin(), dims.end());
  return {H5Screate_simple(static_cast<int>(h.size()), h.data(), nullptr), H5Sclose};
}

Handle intermediate_lcpl() {
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  if (lcpl.valid()) H5Pset_create_intermediate_group(lcpl.get(), 1);
  return lcpl;
}

}  // namespace

struct H5Writer::Impl {
  Handle file;
  bool committed = false;
};

H5Writer::H5Writer(std::filesystem::path final_path) : final_path_(std::move(final_path)) {
  detail::silence_hdf5_errors();
  const std::string name = final_path_.string();
  if (final_path_.empty() || !final_path_.has_filename()) throw IoError(name + ": not a file name");
  const auto dir = directory_of(final_path_);
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw IoError(name + ": output directory '" + dir.string() + "' does not exist");
  if (std::filesystem::is_directory(final_path_, ec))
    throw IoError(name + ": is a directory");

  temp_path_ = final_path_;
  temp_path_ += ".tmp." + std::to_string(::getpid());
  remove_stale_temporaries(final_path_);

  impl_ = std::make_unique<Impl>();  // before the file exists, so that nothing can leak it
  // Created by hand first because HDF5 hides errno: "Permission denied" is the message the
  // user needs. O_TRUNC, not O_EXCL: a stale temp file of a killed run may carry our pid.
  const int fd = ::open(temp_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int err = errno;
    throw IoError(name + ": cannot create '" + temp_path_.string() + "': " + errno_text(err));
  }
  ::close(fd);

  Handle fapl = detail::file_access_plist(true);
  impl_->file = Handle(H5Fcreate(temp_path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
  if (!impl_->file.valid()) {
    std::filesystem::remove(temp_path_, ec);
    throw IoError(name + ": cannot create HDF5 file '" + temp_path_.string() + "'");
  }
}

H5Writer::~H5Writer() {
  if (!impl_ || impl_->committed) return;
  impl_->file.reset();
  std::error_code ec;
  std::filesystem::remove(temp_path_, ec);
}

const std::filesystem::path& H5Writer::final_path() const { return final_path_; }
const std::filesystem::path& H5Writer::temp_path() const { return temp_path_; }

namespace {

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& object, const std::string& what) {
  throw IoError(file.string() + ": " + object + ": " + what);
}

// Distinguishes "already there" (a caller bug worth naming) from HDF5 failures.
bool link_exists(hid_t file, const std::string& path) {
  std::string prefix;
  std::size_t pos = 0;
  while (pos < path.size()) {
    const std::size_t next = path.find('/', pos);
    const std::size_t end = next == std::string::npos ? path.size() : next;
    if (end > pos) {
      if (!prefix.empty() || path.front() == '/') prefix += '/';
      prefix.append(path, pos, end - pos);
      if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    }
    pos = end + 1;
  }
  return true;  // all components present; no components at all is the root group
}

}  // namespace

namespace {
template <class ImplT>
hid_t writable_file(const std::filesystem::path& final, ImplT* impl, const std::string& object) {
  detail::silence_hdf5_errors();
  if (impl == nullptr || impl->committed) fail(final, object, "writer already committed");
  if (!impl->file.valid()) fail(final, object, "writer is closed after a failed commit");
  return impl->file.get();
}

void check_path(const std::filesystem::path& final, const std::string& path) {
  if (path.empty()) fail(final, "\"\"", "empty object path");
}

template <class T>
void write_dataset(const std::filesystem::path& final, hid_t file, const std::string& path, const std::vector<T>& data,
                   const std::vector<std::size_t>& dims) {
  check_path(final, path);
  std::size_t n = 1;
  for (std::size_t d : dims) n *= d;
  if (n != data.size())
    fail(final, path, std::to_string(data.size()) + " values do not match dims " + dims_text(dims));
  if (link_exists(file, path)) fail(final, path, "already exists");

  static_assert(std::is_same_v<T, double> || std::is_same_v<T, std::int64_t>);
  const hid_t file_type = std::is_same_v<T, double> ? H5T_IEEE_F64LE : H5T_STD_I64LE;
  const hid_t mem_type = std::is_same_v<T, double> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64;

  Handle space = simple_space(dims);
  Handle lcpl = intermediate_lcpl();
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (!space.valid() || !lcpl.valid() || !dcpl.valid()) fail(final, path, "cannot set up dataset");
  if (!dims.empty() && n > kChunkThreshold && H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
    // Whole trailing rows per chunk, so that reading particle i touches one chunk.
    std::vector<hsize_t> chunk(dims.begin(), dims.end());
    std::size_t row = 1;
    for (std::size_t i = 1; i < dims.size(); ++i) row *= dims[i];
    std::size_t rows = row >= kChunkElements ? 1 : kChunkElements / row;
    if (rows > dims[0]) rows = dims[0];
    chunk[0] = rows;
    if (H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()) < 0 ||
        H5Pset_deflate(dcpl.get(), 1) < 0)
      fail(final, path, "cannot set up chunked compression");
  }
  Handle dset(H5Dcreate2(file, path.c_str(), file_type, space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT), H5Dclose);
  if (!dset.valid()) fail(final, path, "cannot create dataset");
  // A zero-sized write has no buffer (data() may be null), and nothing to do.
  if (n > 0 && H5Dwrite(dset.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    fail(final, path, "cannot write dataset");
  if (dset.close() < 0) fail(final, path, "cannot close dataset");
}

// vlen C strings end at the first NUL: such a string would not read back as written.
void check_string(const std::filesystem::path& final, const std::string& object, const std::string& s) {
  if (s.find('\0') != std::string::npos) fail(final, object, "string contains a NUL byte");
}

}  // namespace

void H5Writer::create_group(const std::string& path) {
  const hid_t file = writable_file(final_path_, impl_.get(), path);
  check_path(final_path_, path);
  if (link_exists(file, path)) {
    Handle obj(H5Oopen(file, path.c_str(), H5P_DEFAULT), H5Oclose);
    if (obj.valid() && H5Iget_type(obj.get()) == H5I_GROUP) return;
    fail(final_path_, path, "exists and is not a group");
  }
  Handle lcpl = intermediate_lcpl();
  Handle g(H5Gcreate2(file, path.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!g.valid()) fail(final_path_, path, "cannot create group");
}

void H5Writer::set_attr(const std::string& object_path, const std::string& name, const Attr& value) {
  const hid_t file = writable_file(final_path_, impl_.get(), object_path);
  check_path(final_path_, object_path);
  const std::string where = object_path + " attribute '" + name + "'";
  if (name.empty()) fail(final_path_, where, "empty attribute name");
  if (!link_exists(file, object_path)) fail(final_path_, object_path, "no such object");
  Handle obj(H5Oopen(file, object_path.c_str(), H5P_DEFAULT), H5Oclose);
  if (!obj.valid()) fail(final_path_, object_path, "cannot open object");
  const htri_t present = H5Aexists(obj.get(), name.c_str());
  if (present < 0) fail(final_path_, where, "cannot inspect attribute");
  if (present > 0 && H5Adelete(obj.get(), name.c_str()) < 0) fail(final_path_, where, "cannot replace attribute");

  auto create_and_write = [&](hid_t file_type, hid_t mem_type, const std::vector<std::size_t>& dims, const void* buf,
                              std::size_t n) {
    Handle space = simple_space(dims);
    if (!space.valid()) fail(final_path_, where, "cannot create dataspace");
    Handle attr(H5Acreate2(obj.get(), name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    if (!attr.valid()) fail(final_path_, where, "cannot create attribute");
    if (n > 0 && H5Awrite(attr.get(), mem_type, buf) < 0) fail(final_path_, where, "cannot write attribute");
    if (attr.close() < 0) fail(final_path_, where, "cannot close attribute");
  };

  std::visit(
      [&](const auto& v) {
        using V = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<V, double>) {
          create_and_write(H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, &v, 1);
        } else if constexpr (std::is_same_v<V, std::int64_t>) {
          create_and_write(H5T_STD_I64LE, H5T_NATIVE_INT64, {}, &v, 1);
        } else if constexpr (std::is_same_v<V, std::string>) {
          check_string(final_path_, where, v);
          Handle t = detail::fixed_utf8_type(v.size());
          if (!t.valid()) fail(final_path_, where, "cannot create string type");
          const std::string padded = v.empty() ? std::string(1, '\0') : v;
          create_and_write(t.get(), t.get(), {}, padded.data(), 1);
        } else if constexpr (std::is_same_v<V, std::vector<double>>) {
          create_and_write(H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {v.size()}, v.data(), v.size());
        } else {
          static_assert(std::is_same_v<V, std::vector<std::int64_t>>);
          create_and_write(H5T_STD_I64LE, H5T_NATIVE_INT64, {v.size()}, v.data(), v.size());
        }
      },
      value);
}

void H5Writer::write_h5md_header(const std::string& creator_version, const std::string& author) {
  create_group("/h5md");
  set_attr("/h5md", "version", std::vector<std::int64_t>{1, 1});
  create_group("/h5md/author");
  set_attr("/h5md/author", "name", author);
  create_group("/h5md/creator");
  set_attr("/h5md/creator", "name", std::string("edmd"));
  set_attr("/h5md/creator", "version", creator_version);
}

void H5Writer::write(const std::string& path, const std::vector<double>& data, const std::vector<std::size_t>& dims) {
  write_dataset(final_path_, writable_file(final_path_, impl_.get(), path), path, data, dims);
}

void H5Writer::write(const std::string& path, const std::vector<std::int64_t>& data,
                     const std::vector<std::size_t>& dims) {
  write_dataset(final_path_, writable_file(final_path_, impl_.get(), path), path, data, dims);
}

void H5Writer::write_scalar(const std::string& path, double value) {
  write_dataset(final_path_, writable_file(final_path_, impl_.get(), path), path, std::vector<double>{value}, {});
}

void H5Writer::write_string(const std::string& path, const std::string& value) {
  const hid_t file = writable_file(final_path_, impl_.get(), path);
  check_path(final_path_, path);
  check_string(final_path_, path, value);
  if (link_exists(file, path)) fail(final_path_, path, "already exists");
  Handle t = detail::fixed_utf8_type(value.size());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle lcpl = intermediate_lcpl();
  if (!t.valid() || !space.valid() || !lcpl.valid()) fail(final_path_, path, "cannot set up string dataset");
  Handle dset(H5Dcreate2(file, path.c_str(), t.get(), space.get(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  if (!dset.valid()) fail(final_path_, path, "cannot create dataset");
  const std::string padded = value.empty() ? std::string(1, '\0') : value;
  if (H5Dwrite(dset.get(), t.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, padded.data()) < 0)
    fail(final_path_, path, "cannot write dataset");
  if (dset.close() < 0) fail(final_path_, path, "cannot close dataset");
}

void H5Writer::write_time_series(const std::string& group_path, const std::vector<std::int64_t>& step,
                                 const std::vector<double>& time, const std::vector<double>& value, std::size_t width) {
  (void)writable_file(final_path_, impl_.get(), group_path);
  check_path(final_path_, group_path);
  const std::size_t n = step.size();
  if (width == 0) fail(final_path_, group_path, "time series width must be >= 1");
  if (time.size() != n)
    fail(final_path_, group_path, std::to_string(n) + " steps but " + std::to_string(time.size()) + " times");
  if (value.size() != n * width)
    fail(final_path_, group_path,
         std::to_string(value.size()) + " values for " + std::to_string(n) + " steps of width " + std::to_string(width));
  const std::string base = group_path.back() == '/' ? group_path : group_path + "/";
  create_group(group_path);
  write(base + "step", step, {n});
  write(base + "time", time, {n});
  if (width == 1)
    write(base + "value", value, {n});
  else
    write(base + "value", value, {n, width});
}

void H5Writer::commit() {
  const hid_t file = writable_file(final_path_, impl_.get(), std::string("/"));
  const std::string name = final_path_.string();
  if (H5Fflush(file, H5F_SCOPE_LOCAL) < 0) throw IoError(name + ": cannot flush '" + temp_path_.string() + "'");
  if (impl_->file.close() < 0) throw IoError(name + ": cannot close '" + temp_path_.string() + "'");
  // Data must be on disk before the rename is, or a crash could leave a complete-looking name
  // pointing at an empty file.
  if (const int err = fsync_path(temp_path_, false); err != 0)
    throw IoError(name + ": cannot fsync '" + temp_path_.string() + "': " + errno_text(err));
  if (std::rename(temp_path_.c_str(), final_path_.c_str()) != 0) {
    const int err = errno;
    throw IoError(name + ": cannot rename '" + temp_path_.string() + "' into place: " + errno_text(err));
  }
  impl_->committed = true;
  // Makes the rename itself durable. Some filesystems cannot fsync a directory; the file is
  // complete and in place by now, so only a real I/O error is worth reporting.
  if (const int err = fsync_path(directory_of(final_path_), true); err != 0 && err != EINVAL && err != ENOTSUP &&
                                                                      err != EACCES && err != EPERM)
    throw IoError(name + ": cannot fsync directory '" + directory_of(final_path_).string() + "': " + errno_text(err));
}

}  // namespace edmd::io
