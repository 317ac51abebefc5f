#!/usr/bin/env bash
# Prints the section sizes of the bare-metal binary built by tests/embedded (after
# `cd tests/embedded && cargo build --release`). The README quotes the .text figure.
set -euo pipefail
cd "$(dirname "$0")/.."
elf=tests/embedded/target/thumbv7em-none-eabihf/release/quadctl-embedded
size_tool="$(rustc --print sysroot)/lib/rustlib/$(rustc -vV | sed -n 's/^host: //p')/bin/llvm-size"
"$size_tool" -A "$elf" | grep -E '^(section|\.text|\.rodata|\.data|\.bss)'
