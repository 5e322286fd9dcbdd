#!/usr/bin/env bash
# Creates .venv (if needed), installs the Python tools and builds the package into it
# (maturin develop: the compiled module plus an editable link to python/snakepf_rs).
set -euo pipefail
cd "$(dirname "$0")/.."

python=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  "$python" -m venv .venv
fi
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet "maturin>=1.9.4,<2" "numpy>=1.21" "matplotlib>=3.5" "pytest>=7" "mypy>=1.5" "hypothesis>=6" "dask[distributed]>=2023.1" "tqdm>=4.60" "jsonschema>=4" "gymnasium>=1.0,<2" "pandas>=1.5" "pyarrow>=10" "pytest-xdist>=3" "bokeh>=3.4,<4" "playwright>=1.40"
# Its own target dir, so that maturin and cargo do not rebuild each other's pyo3 (TOOLCHAIN §6.2).
VIRTUAL_ENV="$PWD/.venv" PATH="$PWD/.venv/bin:$PATH" \
  .venv/bin/maturin develop --quiet --release --target-dir target/maturin
