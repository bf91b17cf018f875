#pragma once
// Writes one run as an HDF5 file in the H5MD 1.1 layout (https://www.nongnu.org/h5md/h5md.html).
//
// A run file either appears complete under its final name or not at all: everything goes to a
// temporary sibling that commit() renames into place. Analysis scripts can therefore treat the
// presence of a run file as proof that the run finished.
//
// Conventions (shared with H5Reader):
//  * object paths are HDF5 paths; relative ones are taken from the root group;
//  * doubles are stored as IEEE 754 binary64 LE, integers as int64 LE, both row-major;
//  * strings are scalar variable-length UTF-8 (like h5py); they may not contain NUL bytes;
//  * every failure is an edmd::IoError "<final file>: <object>: <what>".
// Not thread-safe: one writer per thread.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <variant>
#include <vector>

namespace edmd::io {

using Attr = std::variant<double, std::int64_t, std::string, std::vector<double>, std::vector<std::int64_t>>;

class H5Writer {
 public:
  // Creates "<final>.tmp.<pid>" next to <final>. Throws IoError (creating nothing) if the
  // directory is missing, not a directory or not writable, or if <final> is a directory.
  explicit H5Writer(std::filesystem::path final_path);
  // Without a successful commit() the temporary file is removed and <final> is left untouched.
  ~H5Writer();
  H5Writer(const H5Writer&) = delete;
  H5Writer& operator=(const H5Writer&) = delete;
  H5Writer(H5Writer&&) = delete;
  H5Writer& operator=(H5Writer&&) = delete;

  // /h5md version=[1,1] (int64), /h5md/author name, /h5md/creator name="edmd", version.
  void write_h5md_header(const std::string& creator_version, const std::string& author = "edmd");
  // Creates intermediate groups; an existing group is accepted, an existing dataset is an error.
  void create_group(const std::string& path);
  // On a group or dataset; an existing attribute of that name is replaced. Vectors are 1D.
  void set_attr(const std::string& object_path, const std::string& name, const Attr& value);
  // Row-major; the product of dims must equal data.size(); dims == {} writes a scalar dataset.
  // Creates intermediate groups; an existing object at `path` is an error. Datasets above 64 Ki
  // elements are chunked and gzip(1)-compressed (lossless, so reading back is exact).
  void write(const std::string& path, const std::vector<double>& data, const std::vector<std::size_t>& dims);
  void write(const std::string& path, const std::vector<std::int64_t>& data, const std::vector<std::size_t>& dims);
  void write_scalar(const std::string& path, double value);
  void write_string(const std::string& path, const std::string& value);
  // H5MD time series <group_path>/{step,time,value}: step int64 [n], time double [n],
  // value [n] (width == 1) or [n, width]. Requires step.size() == time.size() == n and
  // value.size() == n * width, width >= 1.
  void write_time_series(const std::string& group_path, const std::vector<std::int64_t>& step,
                         const std::vector<double>& time, const std::vector<double>& value, std::size_t width = 1);
  // Flush, close, fsync the file, rename it to <final> (atomically replacing an existing file),
  // fsync the directory. Afterwards every write, and a second commit(), throws IoError.
  void commit();

  const std::filesystem::path& final_path() const;
  const std::filesystem::path& temp_path() const;

 private:
  struct Impl;
  std::filesystem::path final_path_;
  std::filesystem::path temp_path_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edmd::io
