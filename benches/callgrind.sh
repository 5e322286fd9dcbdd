#!/usr/bin/env bash
# Instructions per call of forward dynamics, one control step and one closed-loop RK4 step
# (N = 4, 10, 20), counted by callgrind: stable where wall-clock times are not. When the
# hand-written C reference of the project's shared folder is beside the repository
# (../shared/perf-reference/count.sh), its counts follow in the same format, with the ratio of
# our forward dynamics (on each ground) to its articulated-body algorithm.
#
# `benches/callgrind.sh --profile OPERATION` (for example `closed_loop_rk4_step_n4`) prints
# instead where that operation's instructions go: callgrind's top entries by source file and
# function (totals of the 1000 calls), inlined code attributed to where it is written, then
# those entries summed by function, per call (the benchmark built with line tables, in
# target/profile; the same code as the counts').
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = "--profile" ]; then
  operation=${2:?usage: benches/callgrind.sh --profile OPERATION (e.g. closed_loop_rk4_step_n4)}
  # The f32 operations and the control step in water count in binaries of their own
  # (benches/counted.rs says why).
  case "$operation" in
    *_f32_*) bench=instructions_f32 ;;
    *_water_n*) case "$operation" in control_step_*) bench=instructions_water ;; *) bench=instructions ;; esac ;;
    control_step_adaptive_n* | friction_estimator_n*) bench=instructions_adaptive ;;
    forward_dynamics_fixed_n* | forward_dynamics_dyn_n* | control_step_fixed_n* | control_step_dyn_n* | closed_loop_rk4_step_dyn_n*) bench=instructions_any_length ;;
    *) bench=instructions ;;
  esac
  CARGO_PROFILE_BENCH_DEBUG=line-tables-only CARGO_TARGET_DIR=target/profile \
    cargo bench -p snake-benches --bench "$bench" --no-run --quiet 2>/dev/null
  binary=$(ls -t target/profile/release/deps/"$bench"-* | grep -v '\.d$' | head -n 1)
  out=$(mktemp)
  valgrind --tool=callgrind --callgrind-out-file="$out" \
    --toggle-collect="*count_${operation}*" "$binary" --count >/dev/null 2>&1
  listing=$(callgrind_annotate --threshold=95 "$out" | sed -n '/file:function/,/^$/p' \
    | sed -E 's| \[/[^]]*\]$||; s|/root/.cargo/registry/src/[^/]*/||; s|/rustc/[0-9a-f]*/library/||')
  rm -f "$out"
  printf '%s\n\n%14s  function (the entries above summed, per call)\n' "$listing" instructions
  printf '%s\n' "$listing" \
    | sed -nE 's/^ *([0-9,]+) +\( *[0-9.]+%\) +[^:]*:(.*)$/\1 \2/p' \
    | awk '{ gsub(",", "", $1); n = $1; $1 = ""; sum[substr($0, 2)] += n }
           END { for (f in sum) printf "%14.0f  %s\n", sum[f] / 1000, f }' \
    | sort -rn
  exit 0
fi
# The f64, the f32, the water, the adaptive control-step and the any-length operations count in
# five binaries (benches/counted.rs says why).
cargo bench -p snake-benches --bench instructions --bench instructions_f32 --bench instructions_water \
  --bench instructions_adaptive --bench instructions_any_length --no-run --quiet 2>/dev/null
out=$(mktemp)
for bench in instructions instructions_f32 instructions_water instructions_adaptive instructions_any_length; do
  binary=$(ls -t target/release/deps/"$bench"-* | grep -v '\.d$' | head -n 1)
  valgrind --tool=callgrind --callgrind-out-file="$out" "$binary" --count >/dev/null 2>&1
  callgrind_annotate --inclusive=yes --threshold=100 "$out" 2>/dev/null \
    | grep -E "$bench::count_[a-z_0-9]+_n[0-9]+ "
done > "$out.counts"
ours=$(
  sed -E 's/^ *([0-9,]+) .*count_([a-z_0-9]+)_n([0-9]+) .*/\2 \3 \1/' "$out.counts" \
    | sort -k1,1 -k2,2n \
    | while read -r name n total; do
        printf '%-28s %6s %14.0f\n' "$name" "$n" "$(( ${total//,/} / 1000 ))"
      done
)
rm -f "$out" "$out.counts"
printf '%-28s %6s %14s\n' operation N instructions
printf '%s\n' "$ours"
reference=../shared/perf-reference/count.sh
if [ -x "$reference" ] || [ -f "$reference" ]; then
  theirs=$(bash "$reference" 2>/dev/null | tail -n +2) || theirs=""
  printf '%s\n' "$theirs"
  # The ratio of each ground's forward dynamics to the C (whose friction is viscous).
  for ours_name in forward_dynamics forward_dynamics_coulomb forward_dynamics_directional; do
    printf '\n%-28s %6s %14s\n' "$ours_name / hand_c_aba_fd" N ratio
    for n in 4 10 20; do
      a=$(printf '%s\n' "$ours" | awk -v o="$ours_name" -v n="$n" '$1 == o && $2 == n { print $3 }')
      b=$(printf '%s\n' "$theirs" | awk -v n="$n" '$1 == "hand_c_aba_fd" && $2 == n { print $3 }')
      [ -n "$a" ] && [ -n "$b" ] && awk -v n="$n" -v a="$a" -v b="$b" \
        'BEGIN { printf "%-28s %6s %14.3f\n", "", n, a / b }'
    done
  done
fi
