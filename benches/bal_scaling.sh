#!/usr/bin/env bash
# Benchmark (not a test; issue 14): packmap `bal` against Ceres Solver 2.1 (SPARSE_SCHUR, ITERATIVE_SCHUR) on synthetic
# backpack walks (benches/bal_synthetic.py: a street and a closed loop) and on the shared BAL
# problems, same machine, same threads, one after the other. Prints time, iterations, final cost and
# peak RSS of each and the ratios packmap / Ceres of time and of memory. The generated problems go to target/bal_synthetic/ (not in git).
#
# usage: benches/bal_scaling.sh [THREADS] [SIZES...]     (default: 2 threads; 200 1000 3000 10000)
# needs: python3, libceres-dev, cmake, g++ (as bal_vs_ceres.sh), /usr/bin/time.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/.." && pwd)"
threads="${1:-2}"
shift || true
sizes=("${@:-200 1000 3000 10000}")
read -r -a sizes <<< "${sizes[*]}"
target="${CARGO_TARGET_DIR:-$root/target}"
data="${PACKMAP_DATA:-$root/../shared/data}"
gen="$target/bal_synthetic"
mkdir -p "$gen"
"$here/build_ceres_bal.sh" "$target/ceres_bal" "$threads"
ceres="$target/ceres_bal/ceres_bal"
(cd "$root" && cargo build --release --quiet --bin packmap)
packmap="$target/release/packmap"

json_field() { sed -n "s/.*\"$1\": *\"\{0,1\}\([^,\"}]*\).*/\1/p"; }

# run CMD...: one solve under /usr/bin/time; prints "seconds iterations final_cost rss_mb".
run() {
  local out rss
  out=$(/usr/bin/time -f 'RSS_KB %M' "$@" 2> "$gen/time.txt")
  rss=$(sed -n 's/^RSS_KB //p' "$gen/time.txt")
  echo "$(echo "$out" | json_field seconds) $(echo "$out" | json_field iterations) $(echo "$out" | json_field final_cost) $((rss / 1024))"
}

problems=("$data/bal/problem-49-7776-pre.txt")
for kind in street loop; do
  for n in "${sizes[@]}"; do
    f="$gen/$kind-$n.txt"
    [ -f "$f" ] || python3 "$here/bal_synthetic.py" "$kind" "$n" "$f" >&2
    problems+=("$f")
  done
done

echo "packmap and ceres: wall seconds, iterations, final cost, peak RSS; time and mem: packmap / Ceres"
printf '%-22s %-13s | %8s %5s %12s %7s | %8s %5s %12s %7s | %6s %6s\n' problem solver \
  "packmap" iter cost "RSS MB" "ceres s" iter cost "RSS MB" time mem
for f in "${problems[@]}"; do
  header=$(head -1 "$f")
  read -r nc _ _ <<< "$header"
  for solver in sparse_schur iterative_schur dense_schur; do
    # Dense above 500 cameras is not tried: 1000 cameras take ~40 s per factorisation (9000³/3), and
    # 3000 cameras are 27000² doubles (5.8 GB).
    if [ "$solver" = dense_schur ] && [ "$nc" -gt 500 ]; then continue; fi
    # Ceres' ITERATIVE_SCHUR (Schur–Jacobi preconditioner) is set against packmap's sparse_schur,
    # whose numbers are those of the row above: packmap has no iterative solver.
    if [ "$solver" != iterative_schur ]; then
      read -r ps pi pc pr <<< "$(run "$packmap" bal "$f" --json --threads "$threads" --linear-solver "$solver")"
    fi
    read -r cs ci cc cr <<< "$(run "$ceres" "$f" "$solver" "$threads")"
    ratio=$(awk -v a="$ps" -v b="$cs" 'BEGIN { printf "%.2f", a / b }')
    mem=$(awk -v a="$pr" -v b="$cr" 'BEGIN { printf "%.2f", a / b }')
    printf '%-22s %-13s | %8.2f %5d %12.6g %7d | %8.2f %5d %12.6g %7d | %6s %6s\n' "$(basename "$f" .txt)" "$solver" \
      "$ps" "$pi" "$pc" "$pr" "$cs" "$ci" "$cc" "$cr" "$ratio" "$mem"
  done
done
