#pragma once

namespace edmd {
// Recorded in every output file: a run is fixed by its parameters, its seed and this version.
const char* git_version() noexcept;
const char* project_version() noexcept;
// The instruction-set level this build of the engine was compiled for ("x86-64", the baseline,
// "x86-64-v3" or "x86-64-v4"); recorded with the version. Every level gives the same results bit for bit.
const char* isa_level() noexcept;
}  // namespace edmd
