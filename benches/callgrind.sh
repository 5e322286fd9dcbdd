#!/usr/bin/env bash
# Instructions per call of forward dynamics, one control step and one closed-loop RK4 step
# (N = 4, 10, 20), counted by callgrind: stable where wall-clock times are not.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo bench -p snake-benches --bench instructions --no-run --quiet 2>/dev/null
binary=$(ls -t target/release/deps/instructions-* | grep -v '\.d$' | head -n 1)
out=$(mktemp)
valgrind --tool=callgrind --callgrind-out-file="$out" "$binary" --count >/dev/null 2>&1
printf '%-28s %6s %14s\n' operation N instructions
callgrind_annotate --inclusive=yes "$out" 2>/dev/null \
  | grep -E 'instructions::count_[a-z_0-9]+_n[0-9]+ ' \
  | sed -E 's/^ *([0-9,]+) .*count_([a-z_0-9]+)_n([0-9]+) .*/\2 \3 \1/' \
  | sort -k1,1 -k2,2n \
  | while read -r name n total; do
      printf '%-28s %6s %14.0f\n' "$name" "$n" "$(( ${total//,/} / 1000 ))"
    done
rm -f "$out"
