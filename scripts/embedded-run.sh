#!/usr/bin/env bash
# Builds the Cortex-M4F firmware of tests/embedded and runs it on QEMU's mps2-an386 (Cortex-M4
# with FPU) with semihosting. The firmware designs the f32 controller at boot, runs every golden
# vector of tests/data/golden_vectors.bin in a SysTick-driven 1 kHz loop, compares each output
# with the host's f32 result, and prints instruction counts and stack high-water marks. Exits
# non-zero on any mismatch (the firmware's exit status), on a timeout, or if the summary line
# is missing. Installs qemu-system-arm with apt when it is missing (CI runs as root).
#
#   bash scripts/embedded-run.sh                          # opt-level 3 (profile "firmware")
#   EMBEDDED_PROFILE=release bash scripts/embedded-run.sh # opt-level "s", as the size build
set -euo pipefail
cd "$(dirname "$0")/.."

profile="${EMBEDDED_PROFILE:-firmware}"
# -icount shift=6: every instruction advances the virtual clock by exactly 64 ns, which the
# firmware's instruction counter relies on (it calibrates the ratio itself); sleep=off skips
# idle time in wfi instead of waiting for it in real time.
icount="shift=6,align=off,sleep=off"

if ! command -v qemu-system-arm >/dev/null 2>&1; then
    echo "qemu-system-arm not found: installing it with apt"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends qemu-system-arm >/dev/null
fi
qemu-system-arm --version | head -n 1

rustup target add thumbv7em-none-eabihf >/dev/null 2>&1 || true
(cd tests/embedded && cargo build --profile "$profile" --bin firmware)
elf="tests/embedded/target/thumbv7em-none-eabihf/$profile/firmware"

log="$(mktemp)"
trap 'rm -f "$log"' EXIT
status=0
timeout 300 qemu-system-arm -M mps2-an386 -cpu cortex-m4 -nographic -monitor none -serial none \
    -semihosting-config enable=on,target=native -icount "$icount" -kernel "$elf" \
    | tee "$log" || status=$?

if [ "$status" -eq 124 ]; then
    echo "error: the firmware did not finish on mps2-an386 within 300 s" >&2
    exit 1
elif [ "$status" -ne 0 ]; then
    echo "error: the firmware failed on mps2-an386 (exit status $status)" >&2
    exit 1
fi
summary="$(grep -E '^[0-9]+/[0-9]+ golden vectors match$' "$log" || true)"
if [ -z "$summary" ]; then
    echo "error: the firmware printed no golden-vector summary" >&2
    exit 1
fi
read -r got total < <(echo "$summary" | sed -E 's|^([0-9]+)/([0-9]+).*|\1 \2|')
if [ "$got" != "$total" ] || [ "$total" = 0 ]; then
    echo "error: $summary" >&2
    exit 1
fi
echo "embedded run passed: $summary (profile $profile)"
