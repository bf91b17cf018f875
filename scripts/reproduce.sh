#!/usr/bin/env bash
# The main job: dependencies, build, then the Snakemake workflow that regenerates all eight figures,
# checks them against the baselines and writes the report (results/). Extra arguments go to snakemake
# (e.g. --configfile workflow/config/quick.yaml for the quick variant).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
exec snakemake --cores all "$@"
