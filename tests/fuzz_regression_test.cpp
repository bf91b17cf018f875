// Hostile run files through every reader, as a user meets them (the `edmd` command line, which
// runs readers under a watchdog): a clean one-line error or a table, never a crash or a hang.
//  - every input the fuzzer (scripts/fuzz.sh) ever flagged, kept in tests/data/fuzz_regressions/
//  - truncations and byte flips of a fresh run file
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "edmd/export.hpp"
#include "scratch_dir.hpp"

namespace fs = std::filesystem;

namespace {

struct Outcome {
  int code;  // exit code, or 128 + signal
  std::string err;
};

// One reader invocation with a 2 s watchdog.
Outcome read_with_cli(const std::string& file, const std::string& what) {
  const std::string cmd = "EDMD_READ_TIMEOUT=2 " + std::string(EDMD_BINARY) + " export '" + file + "' " + what +
                          " 2>&1 >/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 1024> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st), out};
}

// Every table of a damaged file: exit 0 (readable part), 1 or 2 with one line; at least one refused
// when `expect_refusal`.
void check_all_tables(const std::string& f, bool expect_refusal) {
  int refused = 0;
  for (const auto& [what, desc] : edmd::export_catalogue()) {
    const Outcome o = read_with_cli(f, what);
    ASSERT_TRUE(o.code == 0 || o.code == 1 || o.code == 2) << f << " " << what << ": exit " << o.code << "\n" << o.err;
    if (o.code != 0) {
      ++refused;
      EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << f << " " << what << ": " << o.err;
    }
  }
  if (expect_refusal) EXPECT_GT(refused, 0) << f << ": a damaged file passed every reader";
}

}  // namespace

TEST(FuzzRegressions, EveryKeptInputGivesACleanError) {
  const fs::path dir = fs::path(EDMD_TEST_DATA_DIR) / "fuzz_regressions";
  int n = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".bin") continue;
    ++n;
    check_all_tables(entry.path().string(), true);
  }
  EXPECT_GE(n, 2);  // the leak and the hang inputs (README.md there)
}

TEST(FuzzRegressions, TruncatedAndFlippedRunFiles) {
  const edmd::test::ScratchDir scratch("edmd_fuzzreg");
  const fs::path& dir = scratch.path();
  const std::string run = (dir / "run.h5").string();
  const std::string cmd = std::string(EDMD_BINARY) +
                          " run --nu 0.3 --e 0.9 --box 5,5,5 --relax 1 --collisions-per-particle 10 --quiet "
                          "--observe tcoll,cn,rdf,profile --out " + run;
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::string bytes;
  {
    std::ifstream in(run, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_GT(bytes.size(), 10000u);
  auto write = [&](const std::string& b, int k) {
    std::string f = (dir / ("v" + std::to_string(k) + ".h5")).string();
    std::ofstream(f, std::ios::binary) << b;
    return f;
  };
  int k = 0;
  for (double frac : {0.0, 0.01, 0.1, 0.5, 0.9, 0.999})
    check_all_tables(write(bytes.substr(0, static_cast<std::size_t>(frac * static_cast<double>(bytes.size()))), k++), true);
  std::uint64_t state = 12345;
  for (int m = 0; m < 20; ++m) {
    std::string b = bytes;
    for (int q = 0; q < 8; ++q) {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      auto& c = b[(state >> 33) % b.size()];
      c = static_cast<char>(static_cast<unsigned char>(c) ^ static_cast<unsigned char>(1 + (state >> 20) % 255));
    }
    check_all_tables(write(b, k++), false);
  }
}
