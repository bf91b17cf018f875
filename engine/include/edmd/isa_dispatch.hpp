#pragma once
// Run-time choice of the engine build: the baseline `edmd` (any x86-64 CPU) replaces itself, at
// the start of main(), with its x86-64-v4 sibling (AVX-512) or, on a CPU without AVX-512, its
// x86-64-v3 sibling (AVX2), both built next to it (engine/CMakeLists.txt), when the CPU supports it.
// All builds perform the same IEEE operations (no fused multiply-adds:
// -ffp-contract=off), so a run gives the same bits whichever of them executes it
// (tests/isa_variant_test.sh); the choice is a matter of speed only. The engine code itself knows
// nothing of this (no function multiversioning, whose shared inline code can end up compiled for
// the newer level in the baseline path).
//
// EDMD_ISA selects: unset or "auto" the best the CPU supports, "x86-64" the baseline, "x86-64-v3"
// or "x86-64-v4" that build (an error if the CPU lacks it or the build is missing).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && defined(__linux__)
#include <cpuid.h>
#include <unistd.h>
#define EDMD_ISA_DISPATCH_AVAILABLE 1  // NOLINT(cppcoreguidelines-macro-usage): tested by #if
#endif

namespace edmd {

// The CPU (and the operating system, which must save the AVX registers) supports x86-64-v3:
// AVX, AVX2, FMA, BMI1, BMI2, F16C, LZCNT, MOVBE (what -march=x86-64-v3 may emit).
inline bool cpu_supports_x86_64_v3() noexcept {
#if defined(EDMD_ISA_DISPATCH_AVAILABLE)
  __builtin_cpu_init();
  const bool v3 = __builtin_cpu_supports("avx") && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
                  __builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2");
  unsigned a = 0, b = 0, c = 0, d = 0;
  const bool leaf1 = __get_cpuid(1u, &a, &b, &c, &d) != 0 && (c & (1u << 22)) != 0 && (c & (1u << 29)) != 0;  // MOVBE, F16C
  const bool lzcnt = __get_cpuid(0x80000001u, &a, &b, &c, &d) != 0 && (c & (1u << 5)) != 0;
  return v3 && leaf1 && lzcnt;
#else
  return false;
#endif
}

// The CPU (and the operating system, which must save the AVX-512 registers) supports x86-64-v4
// and PREFETCHW.
inline bool cpu_supports_x86_64_v4() noexcept {
#if defined(EDMD_ISA_DISPATCH_AVAILABLE)
  __builtin_cpu_init();
  const bool v4 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                  __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
                  __builtin_cpu_supports("avx512cd");
  unsigned a = 0, b = 0, c = 0, d = 0;
  const bool prfchw = __get_cpuid(0x80000001u, &a, &b, &c, &d) != 0 && (c & (1u << 8)) != 0;
  return cpu_supports_x86_64_v3() && v4 && prfchw;
#else
  return false;
#endif
}

namespace detail {
// execv() `variant` from this executable's directory if it is there; returns only if it is not
// (or the exec failed).
inline void exec_sibling([[maybe_unused]] char** argv, [[maybe_unused]] const char* variant) {
#if defined(EDMD_ISA_DISPATCH_AVAILABLE)
  std::string path(4096, '\0');
  const ssize_t len = ::readlink("/proc/self/exe", path.data(), path.size() - 1);
  if (len <= 0) return;
  path.resize(static_cast<std::size_t>(len));
  path.resize(path.rfind('/') + 1);
  path += variant;
  if (::access(path.c_str(), X_OK) == 0) ::execv(path.c_str(), argv);
#endif
}
}  // namespace detail

// Replace this process by the x86-64-v4 build `v4` or else the x86-64-v3 build `v3` (file names
// in this executable's directory; nullptr: not built) when EDMD_ISA and the CPU call for it;
// returns if the baseline is to run. Exits with status 2 and a one-line message if EDMD_ISA asks
// for something that cannot run.
inline void exec_isa_variant(char** argv, const char* v4, const char* v3, const char* program) {
  const char* want = std::getenv("EDMD_ISA");
  const bool automatic = want == nullptr || *want == '\0' || std::strcmp(want, "auto") == 0;
  if (!automatic && std::strcmp(want, "x86-64") == 0) return;
  const bool ask4 = !automatic && std::strcmp(want, "x86-64-v4") == 0;
  const bool ask3 = !automatic && std::strcmp(want, "x86-64-v3") == 0;
  if (!automatic && !ask4 && !ask3) {
    std::fprintf(stderr, "%s: error: EDMD_ISA=%s: expected auto, x86-64, x86-64-v3 or x86-64-v4\n", program, want);
    std::exit(2);
  }
  const auto fail = [&](const char* why) {
    std::fprintf(stderr, "%s: error: EDMD_ISA=%s but %s\n", program, want, why);
    std::exit(2);
  };
  if (automatic || ask4) {
    if (cpu_supports_x86_64_v4()) {
      if (v4 != nullptr) detail::exec_sibling(argv, v4);  // returns only on failure
      if (ask4) fail("the x86-64-v4 build cannot be run (not built or installed?)");
    } else if (ask4) {
      fail("this CPU lacks AVX-512 (x86-64-v4) or PREFETCHW");
    }
  }
  if (automatic || ask3) {
    if (cpu_supports_x86_64_v3()) {
      if (v3 != nullptr) detail::exec_sibling(argv, v3);
      if (ask3) fail("the x86-64-v3 build cannot be run (not built or installed?)");
    } else if (ask3) {
      fail("this CPU lacks AVX2 (x86-64-v3)");
    }
  }
}

}  // namespace edmd
