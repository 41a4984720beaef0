#!/usr/bin/env bash
# Owns: regenerating the seed inputs of fuzz_checkpoint (tests/fuzz/corpus_checkpoint/) with a given silodem, for
# the current checkpoint format. Not here: the fuzz target (fuzz_checkpoint.cpp), running it (README.md, Fuzzing).
#
# Usage: tests/fuzz/make_corpus_checkpoint.sh [SILODEM] (default build/silodem), from the source root. Writes:
#   n3_fill.bin          a checkpoint taken in the fill (3 grains)
#   n3_recorded.bin      one taken in the recorded phase: both observers' states inside (analysis sums, frames)
#   n3_fill_payload.bin  n3_fill.bin's payload behind an odd first byte (the target wraps it in header and checksum)
#   truncated.bin        n3_fill.bin cut after its first 40 bytes
set -euo pipefail
bin=$(realpath "${1:-build/silodem}")
out=$(realpath tests/fuzz/corpus_checkpoint)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
cat >n3.toml <<'EOF'
[particles]
count = 3
[silo]
width = 6.0
orifice_width = 2.0
[fill]
min_steps = 1000
[run]
seed = 1
transient_steps = 1000
steps = 4000
[analysis]
sample_every = 100
[output]
snapshot_every = 500
EOF
"$bin" run n3.toml --out full >/dev/null 2>&1
fill=$(sed -n 's/.*"fill_steps": *\([0-9]*\).*/\1/p' full/summary.json)
[ -n "$fill" ] || { echo "make_corpus_checkpoint.sh: no fill_steps in full/summary.json" >&2; exit 1; }
stopped() {  # $1: step to stop at, $2: seed file name
  local status=0
  "$bin" run n3.toml --out "run-$1" --stop-at-step "$1" >/dev/null 2>&1 || status=$?
  [ "$status" -eq 3 ] || { echo "make_corpus_checkpoint.sh: --stop-at-step $1 gave exit $status, not 3" >&2; exit 1; }
  cp "run-$1/checkpoint.bin" "$out/$2"
}
stopped $((fill / 2)) n3_fill.bin
stopped $((fill + 1000 + 2000)) n3_recorded.bin
size=$(stat -c %s "$out/n3_fill.bin")
# The payload: after the 24-byte header (magic, version, reserved, payload size), before the 8-byte checksum.
{ printf '\001'; tail -c +25 "$out/n3_fill.bin" | head -c $((size - 24 - 8)); } >"$out/n3_fill_payload.bin"
head -c 40 "$out/n3_fill.bin" >"$out/truncated.bin"
ls -l "$out"
