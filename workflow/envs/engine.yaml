# Software of the rules that call the edmd engine (run, summary, export, theory, build_engine).
# The reference environment is Debian 12 with the packages of scripts/install-deps.sh; this file
# documents the same stack for `snakemake --use-conda` (not used by default). edmd itself is
# built from this repository (rule build_engine / scripts/build.sh).
channels: [conda-forge]
dependencies:
  - cmake>=3.25
  - cxx-compiler
  - clangxx        # the release and bench presets build with Clang (CMakePresets.json)
  - hdf5=1.10
  - eigen>=3.3
  - cli11
  - fmt=9
