// A fresh, empty directory for one test, removed afterwards.
// Why not "<tmp>/name_<pid>": on a fresh machine two ctest runs (release, then ASan) reuse the
// same small PIDs, so a directory left by the first run made the second run's test see a stale
// file (CI failed so: a checkpoint's ".tmp" directory from the earlier run made the first,
// supposedly clean write fail). mkdtemp creates a new name atomically, so nothing is inherited.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

namespace edmd::test {

class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix) {
    std::string tmpl = (std::filesystem::temp_directory_path() / (prefix + "_XXXXXX")).string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + tmpl);
    path_ = tmpl;
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  ~ScratchDir() {
    namespace fs = std::filesystem;
    std::error_code ec;
    // A test may have made a subdirectory read-only; remove_all would then fail.
    for (const auto& e : fs::recursive_directory_iterator(path_, ec))
      if (e.is_directory(ec)) fs::permissions(e.path(), fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace edmd::test
