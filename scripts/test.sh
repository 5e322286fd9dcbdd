#!/usr/bin/env bash
# The whole test suite: formatting, lints, the no_std proof, the Rust tests, and the Python
# package (built into .venv) with its tests and stub check.
set -euo pipefail
cd "$(dirname "$0")/.."

# Each step's wall time, printed at the end (the README quotes them).
started=$SECONDS
timings=()
current=""
finish_step() {
  if [ -n "$current" ]; then
    timings+=("$(printf '%5d s  %s' $((SECONDS - step_started)) "$current")")
  fi
}
step() {
  finish_step
  current="$*"
  step_started=$SECONDS
  printf '\n==> %s\n' "$*"
}

step "shell scripts parse (CI's entry point and every script)"
for script in .ci/run scripts/*.sh benches/*.sh; do
  bash -n "$script"
done

step "formatting"
cargo fmt --all -- --check

step "lints"
cargo clippy --workspace --all-targets -- -D warnings

step "no_std: the core alone, no default features"
cargo build -p snake-core --no-default-features
step "no_std: the core linked into a no_std staticlib with its own panic handler"
cargo build --manifest-path ci/nostd-check/Cargo.toml
step "no_std: no std feature anywhere in the core's dependency graph"
if cargo tree -p snake-core -F serde -e features,normal | grep 'feature "std"'; then
  echo "error: std is enabled in the core's dependency graph" >&2
  exit 1
fi

step "API docs build without broken links"
RUSTDOCFLAGS="-D warnings" cargo doc --quiet --no-deps -p snake-core --all-features
RUSTDOCFLAGS="-D warnings" cargo doc --quiet --no-deps -p snakepf

step "Rust tests (unit, integration, doc)"
# The bindings have no Rust tests: the Python tests exercise them, in the one release build of
# them that scripts/setup-python.sh makes (a test-profile build of them would cost minutes).
cargo test --workspace --exclude snake-py

step "benchmarks, quick mode (so they never rot; numbers in docs/performance.md come from full runs)"
cargo bench -p snake-benches --bench step -- --quick --noplot

step "Python package: build into .venv"
scripts/setup-python.sh

step "a browser for the viewer's tests"
scripts/setup-browser.sh

step "Python tests (pytest, stubtest)"
cargo build --quiet --release --example paper
# Two workers (pytest-xdist): most tests are single-threaded, so the second core would idle.
SNAKEPF_PAPER_EXAMPLE="$PWD/target/release/examples/paper" .venv/bin/python -m pytest -q -n 2 python/tests

finish_step
printf '\nall tests passed in %d s:\n' $((SECONDS - started))
printf '%s\n' "${timings[@]}"
