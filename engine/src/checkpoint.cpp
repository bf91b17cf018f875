#include "edmd/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <bit>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace edmd::ckpt {
namespace {

constexpr char kMagic[8] = {'E', 'D', 'M', 'D', 'C', 'K', 'P', '1'};
// Far above any real checkpoint (N = 1e6 with every observer is ~200 MB): a corrupt length
// field must not make the reader allocate terabytes.
constexpr std::uint64_t kMaxPayload = std::uint64_t{1} << 36;

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string errno_text(int err) { return std::error_code(err, std::generic_category()).message(); }

template <class T>
void append(std::string& s, const T& v) {
  const auto bytes = std::bit_cast<std::array<char, sizeof(T)>>(v);
  s.append(bytes.data(), bytes.size());
}

// Reads the bytes of one T (the inverse of append).
template <class T>
bool read_value(std::istream& in, T& v) {
  std::array<char, sizeof(T)> bytes{};
  if (!in.read(bytes.data(), bytes.size())) return false;
  v = std::bit_cast<T>(bytes);
  return true;
}

// Writes all of `data` to fd; returns 0 or errno (a short write on a full disk is ENOSPC).
int write_all(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t k = ::write(fd, data, n);
    if (k < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (k == 0) return ENOSPC;
    data += k;
    n -= static_cast<std::size_t>(k);
  }
  return 0;
}

}  // namespace

void Writer::put_bytes(std::string_view key, std::size_t elem, std::size_t count, const void* data) {
  append(payload_, static_cast<std::uint32_t>(key.size()));
  payload_.append(key);
  append(payload_, static_cast<std::uint32_t>(elem));
  append(payload_, static_cast<std::uint64_t>(count));
  if (count) payload_.append(static_cast<const char*>(data), elem * count);
}

Reader::Reader(std::string payload, std::string source) : payload_(std::move(payload)), source_(std::move(source)) {
  std::size_t at = 0;
  auto take = [&](void* dst, std::size_t n) {
    if (payload_.size() - at < n) throw IoError(source_ + ": corrupt checkpoint (entry runs past the end)");
    std::memcpy(dst, payload_.data() + at, n);
    at += n;
  };
  while (at < payload_.size()) {
    std::uint32_t klen = 0, elem = 0;
    std::uint64_t count = 0;
    take(&klen, sizeof klen);
    if (klen > 256 || payload_.size() - at < klen) throw IoError(source_ + ": corrupt checkpoint (bad key)");
    std::string key = payload_.substr(at, klen);
    at += klen;
    take(&elem, sizeof elem);
    take(&count, sizeof count);
    if (elem == 0 || elem > 65536 || count > (payload_.size() - at) / elem)
      throw IoError(source_ + ": corrupt checkpoint (entry '" + key + "' runs past the end)");
    index_[key] = Entry{elem, static_cast<std::size_t>(count), at};
    at += elem * count;
  }
}

const Reader::Entry& Reader::entry(std::string_view key, std::size_t elem) const {
  const auto it = index_.find(std::string(key));
  if (it == index_.end()) throw IoError(source_ + ": checkpoint has no entry '" + std::string(key) + "'");
  if (it->second.elem != elem)
    throw IoError(source_ + ": checkpoint entry '" + std::string(key) + "' has the wrong element size");
  return it->second;
}

void write_file(const std::string& path, const Writer& w) {
  namespace fs = std::filesystem;
  const fs::path final_path(path);
  const fs::path dir = final_path.parent_path().empty() ? fs::path(".") : final_path.parent_path();
  const std::string tmp = path + ".tmp";
  std::string bytes(kMagic, sizeof kMagic);
  append(bytes, static_cast<std::uint64_t>(w.payload().size()));
  bytes += w.payload();
  append(bytes, fnv1a(w.payload()));

  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError("cannot write checkpoint '" + tmp + "': " + errno_text(errno));
  int err = write_all(fd, bytes.data(), bytes.size());
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) {
    ::unlink(tmp.c_str());
    throw IoError("cannot write checkpoint '" + tmp + "': " + errno_text(err) + " (the previous checkpoint is kept)");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    err = errno;
    ::unlink(tmp.c_str());
    throw IoError("cannot rename checkpoint into '" + path + "': " + errno_text(err));
  }
  // The rename itself must be durable before the run goes on and may be killed.
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);  // some filesystems cannot fsync a directory; the file itself is on disk
    ::close(dfd);
  }
}

Reader read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open checkpoint");
  char magic[sizeof kMagic] = {};
  std::uint64_t len = 0;
  if (!in.read(magic, sizeof magic) || std::memcmp(magic, kMagic, sizeof kMagic) != 0)
    throw IoError(path + ": not an edmd checkpoint");
  if (!read_value(in, len) || len > kMaxPayload)
    throw IoError(path + ": corrupt checkpoint (bad length)");
  std::string payload(len, '\0');
  std::uint64_t hash = 0;
  if (!in.read(payload.data(), static_cast<std::streamsize>(len)) ||
      !read_value(in, hash))
    throw IoError(path + ": truncated checkpoint");
  if (in.peek() != std::char_traits<char>::eof()) throw IoError(path + ": corrupt checkpoint (trailing bytes)");
  if (fnv1a(payload) != hash) throw IoError(path + ": corrupt checkpoint (checksum mismatch)");
  return {std::move(payload), path};
}

}  // namespace edmd::ckpt
