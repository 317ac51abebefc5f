#!/usr/bin/env bash
# Every test of quadctl, Rust and Python, from a fresh clone. This is the README's test command
# and what CI runs (.ci/run). It installs what it needs (Rust target and components, a Python
# venv in .venv) and fails loudly on the first error.
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n==> %s\n' "$*"; }

step "toolchain: thumbv7em-none-eabihf target, rustfmt, clippy, llvm-tools"
rustup target add thumbv7em-none-eabihf
rustup component add rustfmt clippy llvm-tools

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy -D warnings"
cargo clippy --workspace --all-targets -- -D warnings

step "cargo test (release: the proptest suites run 10,000 cases)"
cargo test --workspace --exclude quadctl-py --release

step "no_std proof: bare-metal Cortex-M4F binary (tests/embedded)"
(cd tests/embedded && cargo build --release)
bash scripts/embedded-run.sh
bash scripts/embedded-size.sh

step "Python package: pip install, stubtest, pytest"
bash scripts/test-python.sh
