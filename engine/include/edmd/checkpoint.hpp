#pragma once
// Checkpoint files: the complete state of a run as named binary arrays.
//
// A checkpoint must restore a run bit for bit, so every value is stored as its exact bytes
// (no text round trip of doubles). The file is: magic "EDMDCKP1", payload length (u64), the
// payload (entries: key length u32, key, element size u32, element count u64, bytes), and an
// FNV-1a 64 hash of the payload. A truncated, corrupt or foreign file is refused with IoError
// naming it. The byte order is the machine's: a checkpoint resumes on the machine type that
// wrote it (run files, not checkpoints, are the portable record).
//
// Files are written atomically: a temporary name in the same directory, fsync, rename, fsync of
// the directory; a failure at any step (disk full, unwritable directory) leaves the previous
// checkpoint untouched and throws IoError.
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "edmd/error.hpp"

namespace edmd::ckpt {

class Writer {
 public:
  template <class T>
  void put(std::string_view key, const T* data, std::size_t count) {
    static_assert(std::is_trivially_copyable_v<T>);
    put_bytes(key, sizeof(T), count, data);
  }
  template <class T>
  void put(std::string_view key, const std::vector<T>& v) {
    put(key, v.data(), v.size());
  }
  template <class T>
  void value(std::string_view key, const T& v) {
    put(key, &v, 1);
  }
  void string(std::string_view key, std::string_view s) { put_bytes(key, 1, s.size(), s.data()); }
  const std::string& payload() const noexcept { return payload_; }

 private:
  void put_bytes(std::string_view key, std::size_t elem, std::size_t count, const void* data);
  std::string payload_;
};

class Reader {
 public:
  // Parses a payload; `source` names the file in error messages.
  Reader(std::string payload, std::string source);
  bool has(std::string_view key) const { return index_.contains(std::string(key)); }
  template <class T>
  std::vector<T> get(std::string_view key) const {
    static_assert(std::is_trivially_copyable_v<T>);
    const Entry& e = entry(key, sizeof(T));
    std::vector<T> v(e.count);
    if (e.count) std::memcpy(v.data(), payload_.data() + e.offset, e.count * sizeof(T));
    return v;
  }
  template <class T>
  T value(std::string_view key) const {
    const auto v = get<T>(key);
    if (v.size() != 1) throw IoError(source_ + ": checkpoint entry '" + std::string(key) + "' is not a single value");
    return v[0];
  }
  std::string string(std::string_view key) const {
    const Entry& e = entry(key, 1);
    return payload_.substr(e.offset, e.count);
  }
  const std::string& source() const noexcept { return source_; }

 private:
  struct Entry {
    std::size_t elem = 0, count = 0, offset = 0;
  };
  const Entry& entry(std::string_view key, std::size_t elem) const;
  std::string payload_, source_;
  std::map<std::string, Entry> index_;
};

// Atomic write (see above). Throws IoError.
void write_file(const std::string& path, const Writer& w);
// Throws IoError for a missing, truncated, corrupt or foreign file.
Reader read_file(const std::string& path);

}  // namespace edmd::ckpt
