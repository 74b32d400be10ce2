#!/usr/bin/env bash
# Benchmark (not a test): `packmap bal` against Ceres Solver 2.1 on the same machine, same threads
# (bundle.md §9). Builds benches/ceres_bal.cc against Debian's libceres-dev and runs both.
#
# usage: benches/bal_vs_ceres.sh [BAL_FILE] [THREADS] [REPEATS]
# needs: libceres-dev (apt-get install -y libceres-dev), g++, pkg-config or cmake.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/.." && pwd)"
file="${1:-${PACKMAP_DATA:-$root/../shared/data}/bal/problem-49-7776-pre.txt}"
threads="${2:-2}"
repeats="${3:-3}"
target="${CARGO_TARGET_DIR:-$root/target}"
build="$target/ceres_bal"
mkdir -p "$build"
rm -f "$build"/*.times

"$here/build_ceres_bal.sh" "$build" "$threads"

(cd "$root" && cargo build --release --quiet --bin packmap)
packmap="$target/release/packmap"

json_field() { sed -n "s/.*\"$1\": *\"\{0,1\}\([^,\"}]*\).*/\1/p"; }

best() { sort -g | head -1; }

declare -A best_s best_cost
for run in $(seq "$repeats"); do
  out=$("$packmap" bal "$file" --json --threads "$threads")
  echo "packmap      run $run: $out"
  echo "$out" | json_field seconds >> "$build/packmap.times"
  best_cost[packmap]=$(echo "$out" | json_field final_cost)
  for solver in dense_schur sparse_schur; do
    out=$("$build/ceres_bal" "$file" "$solver" "$threads")
    echo "ceres $solver run $run: $out"
    echo "$out" | json_field seconds >> "$build/$solver.times"
    best_cost[$solver]=$(echo "$out" | json_field final_cost)
  done
done
for k in packmap dense_schur sparse_schur; do
  best_s[$k]=$(best < "$build/$k.times")
  rm -f "$build/$k.times"
done
ceres_best=$(printf '%s\n%s\n' "${best_s[dense_schur]}" "${best_s[sparse_schur]}" | best)
echo
echo "file: $file, threads: $threads, best of $repeats"
printf 'packmap bal          %8.3f s  final cost %s\n' "${best_s[packmap]}" "${best_cost[packmap]}"
printf 'ceres DENSE_SCHUR    %8.3f s  final cost %s\n' "${best_s[dense_schur]}" "${best_cost[dense_schur]}"
printf 'ceres SPARSE_SCHUR   %8.3f s  final cost %s\n' "${best_s[sparse_schur]}" "${best_cost[sparse_schur]}"
awk -v a="${best_s[packmap]}" -v b="$ceres_best" 'BEGIN { printf "ratio packmap / best Ceres: %.3f\n", a / b }'
