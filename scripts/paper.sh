#!/usr/bin/env bash
# The main job: installs the package into .venv if needed, then runs the paper's scenario,
# prints its summary and writes the time series and figures to out/paper (or to $1).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-python.sh
.venv/bin/python -m snakepf_rs run --out "${1:-out/paper}" --gif
