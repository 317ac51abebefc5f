#!/usr/bin/env bash
# Prints the section sizes of the bare-metal binaries of tests/embedded:
#   quadctl-embedded  the f32 design and the tick alone (`cd tests/embedded && cargo build --release`,
#                     opt-level "s"): the controller's footprint, quoted in the README;
#   firmware          the QEMU golden-vector firmware (built by scripts/embedded-run.sh, profile
#                     "firmware", opt-level 3), if it has been built: the controller plus the
#                     golden table (.rodata), semihosting and the measurement code.
set -euo pipefail
cd "$(dirname "$0")/.."
size_tool="$(rustc --print sysroot)/lib/rustlib/$(rustc -vV | sed -n 's/^host: //p')/bin/llvm-size"
dir=tests/embedded/target/thumbv7em-none-eabihf
for elf in "$dir/release/quadctl-embedded" "$dir/firmware/firmware"; do
    [ -f "$elf" ] || continue
    echo "$elf"
    "$size_tool" -A "$elf" | grep -E '^(section|\.vector_table|\.text|\.rodata|\.data|\.bss|\.uninit)'
done
