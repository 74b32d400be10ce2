#!/usr/bin/env bash
# Benchmark (not a test; issue 14): packmap `bal` against Ceres Solver 2.1 SPARSE_SCHUR on synthetic
# backpack walks (benches/bal_synthetic.py: a street and a closed loop) and on the shared BAL
# problems, same machine, same threads, one after the other. Prints time and peak RSS of each and
# the ratio packmap / Ceres. The generated problems go to target/bal_synthetic/ (not in git).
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

# run LABEL CMD...: one solve under /usr/bin/time; prints "seconds final_cost rss_mb".
run() {
  local out rss
  out=$(/usr/bin/time -f 'RSS_KB %M' "$@" 2> "$gen/time.txt")
  rss=$(sed -n 's/^RSS_KB //p' "$gen/time.txt")
  echo "$(echo "$out" | json_field seconds) $(echo "$out" | json_field final_cost) $((rss / 1024))"
}

problems=("$data/bal/problem-49-7776-pre.txt")
for kind in street loop; do
  for n in "${sizes[@]}"; do
    f="$gen/$kind-$n.txt"
    [ -f "$f" ] || python3 "$here/bal_synthetic.py" "$kind" "$n" "$f" >&2
    problems+=("$f")
  done
done

printf '%-28s %-13s %9s %12s %8s %9s %12s %8s %7s\n' problem packmap s cost "RSS MB" "ceres s" cost "RSS MB" ratio
for f in "${problems[@]}"; do
  header=$(head -1 "$f")
  read -r nc _ _ <<< "$header"
  for solver in sparse_schur dense_schur; do
    # Dense above 500 cameras is not tried: 1000 cameras take ~40 s per factorisation (9000³/3), and
    # 3000 cameras are 27000² doubles (5.8 GB).
    if [ "$solver" = dense_schur ] && [ "$nc" -gt 500 ]; then continue; fi
    read -r ps pc pr <<< "$(run "$packmap" bal "$f" --json --threads "$threads" --linear-solver "$solver")"
    read -r cs cc cr <<< "$(run "$ceres" "$f" "$solver" "$threads")"
    ratio=$(awk -v a="$ps" -v b="$cs" 'BEGIN { printf "%.2f", a / b }')
    printf '%-28s %-13s %9.2f %12.6g %8d %9.2f %12.6g %8d %7s\n' "$(basename "$f" .txt)" "$solver" "$ps" "$pc" "$pr" "$cs" "$cc" "$cr" "$ratio"
  done
done
