#pragma once
// Reads a run file written by H5Writer (or by any tool, e.g. h5py, that follows the same
// layout). Opening checks that the file is an edmd H5MD file, so a wrong or damaged input is
// reported at once instead of as a missing dataset later.
//
// Every failure is an edmd::IoError with a one-line message "<file>: <object>: <what>"; HDF5's
// own error printing is switched off.
//
// Type rules:
//  * read_doubles / read_scalar / attr_double / attr_doubles accept any integer or float
//    storage (HDF5 converts; a value not exactly representable as double is an error).
//  * read_ints / attr_int / attr_ints accept integer storage only (a float would be truncated),
//    any width and signedness; values outside int64 are an error.
//  * read_string / attr_string accept fixed- and variable-length strings (ASCII or UTF-8);
//    a fixed-length string ends at its first NUL (space-padded ones lose trailing spaces).
//  * Scalar reads (read_scalar, read_string, attr_double, attr_int, attr_string) require exactly
//    one element: a scalar dataspace or any shape holding one element.
//  * Array reads accept any rank and return the elements flattened in row-major order; the
//    shape goes to *dims (scalar dataspace: dims = {}, one element; null dataspace: dims = {0}). The caller checks the rank.
// Not thread-safe: one reader per thread.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace edmd::io {

class H5Reader {
 public:
  // Throws IoError: "<file>: no such file", "<file>: not a readable HDF5 file" (not HDF5,
  // truncated, corrupt), "<file>: not an edmd run file (...)" (no /h5md group, no creator, or
  // /h5md/creator name != "edmd").
  explicit H5Reader(std::filesystem::path path);
  ~H5Reader();
  H5Reader(H5Reader&& other) noexcept;
  H5Reader& operator=(H5Reader&& other) noexcept;
  H5Reader(const H5Reader&) = delete;
  H5Reader& operator=(const H5Reader&) = delete;

  // True if the path resolves to an object (group or dataset); dangling links are false.
  bool exists(const std::string& path) const;
  // Names of the links in a group, sorted byte-wise.
  std::vector<std::string> list(const std::string& group_path) const;
  double read_scalar(const std::string& path) const;
  std::string read_string(const std::string& path) const;
  std::vector<double> read_doubles(const std::string& path, std::vector<std::size_t>* dims = nullptr) const;
  std::vector<std::int64_t> read_ints(const std::string& path, std::vector<std::size_t>* dims = nullptr) const;
  bool has_attr(const std::string& object_path, const std::string& name) const;  // object must exist
  double attr_double(const std::string& object_path, const std::string& name) const;
  std::int64_t attr_int(const std::string& object_path, const std::string& name) const;
  std::string attr_string(const std::string& object_path, const std::string& name) const;
  std::vector<double> attr_doubles(const std::string& object_path, const std::string& name) const;
  std::vector<std::int64_t> attr_ints(const std::string& object_path, const std::string& name) const;

  const std::filesystem::path& path() const;

 private:
  struct Impl;
  std::filesystem::path path_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edmd::io
