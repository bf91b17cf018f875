#pragma once
// Run-time choice of the engine build: the baseline `edmd` (any x86-64 CPU) replaces itself, at
// the start of main(), with its x86-64-v4 sibling (AVX-512; built next to it, engine/CMakeLists.txt)
// when the CPU supports it. Both builds perform the same IEEE operations (no fused multiply-adds:
// -ffp-contract=off), so a run gives the same bits whichever of them executes it
// (tests/isa_variant_test.sh); the choice is a matter of speed only. The engine code itself knows
// nothing of this (no function multiversioning, whose shared inline code can end up compiled for
// the newer level in the baseline path).
//
// EDMD_ISA selects: unset or "auto" the best the CPU supports, "x86-64" the baseline, "x86-64-v4"
// that build (an error if the CPU lacks it or the build is missing).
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

// The CPU (and the operating system, which must save the AVX-512 registers) supports x86-64-v4
// and PREFETCHW.
inline bool cpu_supports_x86_64_v4() noexcept {
#if defined(EDMD_ISA_DISPATCH_AVAILABLE)
  __builtin_cpu_init();
  const bool v4 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi2") &&
                  __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                  __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
                  __builtin_cpu_supports("avx512cd");
  unsigned a = 0, b = 0, c = 0, d = 0;
  const bool prfchw = __get_cpuid(0x80000001u, &a, &b, &c, &d) != 0 && (c & (1u << 8)) != 0;
  return v4 && prfchw;
#else
  return false;
#endif
}

// Replace this process by `variant` (a file name in this executable's directory) when EDMD_ISA
// and the CPU call for it; returns if the baseline is to run. Exits with status 2 and a one-line
// message if EDMD_ISA asks for something that cannot run.
inline void exec_isa_variant(char** argv, const char* variant, const char* program) {
  const char* want = std::getenv("EDMD_ISA");
  const bool automatic = want == nullptr || *want == '\0' || std::strcmp(want, "auto") == 0;
  if (!automatic && std::strcmp(want, "x86-64") == 0) return;
  if (!automatic && std::strcmp(want, "x86-64-v4") != 0) {
    std::fprintf(stderr, "%s: error: EDMD_ISA=%s: expected auto, x86-64 or x86-64-v4\n", program, want);
    std::exit(2);
  }
#if defined(EDMD_ISA_DISPATCH_AVAILABLE)
  if (cpu_supports_x86_64_v4()) {
    std::string path(4096, '\0');
    const ssize_t len = ::readlink("/proc/self/exe", path.data(), path.size() - 1);
    if (len > 0) {
      path.resize(static_cast<std::size_t>(len));
      path.resize(path.rfind('/') + 1);
      path += variant;
      if (::access(path.c_str(), X_OK) == 0) ::execv(path.c_str(), argv);  // returns only on failure
    }
    if (automatic) return;
    std::fprintf(stderr, "%s: error: EDMD_ISA=x86-64-v4 but %s cannot be run (not built or installed?)\n", program,
                 variant);
    std::exit(2);
  }
#else
  (void)argv;
  (void)variant;
#endif
  if (automatic) return;
  std::fprintf(stderr, "%s: error: EDMD_ISA=x86-64-v4 but this CPU lacks AVX-512 (x86-64-v4) or PREFETCHW\n", program);
  std::exit(2);
}

}  // namespace edmd
