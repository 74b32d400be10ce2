#!/usr/bin/env bash
# Benchmark (not a test): the thesis' proof-of-concept Tables 6.7 (near, about 20 m) and 6.8 (far, about
# 40 m) beside packmap (Ellum 2001, §6.2): config/designs/thesis-table-6-7-near.toml and -6-8-far.toml
# with walk.photos 3 or 6 and object.points 1 … 30, each predicted by `packmap plan --design` and
# simulated SEEDS times (`--monte-carlo`). Prints a Markdown table: the plan's RMSE, the Monte Carlo's
# pooled RMSE and the thesis' RMSE (horizontal, vertical) with the percentile of the thesis' RMSE among
# packmap's per-seed RMSEs. Table 6.7's two 3-image sets "A" and "B" are both set beside the one
# 3-image design.
#
# usage: PACKMAP_BIN=target/release/packmap benches/thesis_tables_6_7_6_8.sh [SEEDS]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/.." && pwd)"
bin="${PACKMAP_BIN:-$root/target/release/packmap}"
seeds="${1:-100}"
[[ -x "$bin" ]] || { echo "thesis_tables_6_7_6_8: no packmap binary at $bin (set PACKMAP_BIN)" >&2; exit 2; }
[[ "$seeds" =~ ^[1-9][0-9]*$ ]] || { echo "thesis_tables_6_7_6_8: SEEDS must be a positive integer" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
run() { # design photos points
  local out="$work/$(basename "$1" .toml)-$2-$3.json"
  sed -e "s/^photos = .*/photos = $2/" -e "s/^points = .*/points = $3/" "$1" > "$work/d.toml"
  # A target every design meets: only the prediction and its Monte Carlo are wanted.
  "$bin" plan --design "$work/d.toml" --target 1e9,1e9 --monte-carlo "$seeds" --json > "$out"
}
for n in 3 6; do
  for p in 1 2 5 10; do run "$root/config/designs/thesis-table-6-7-near.toml" "$n" "$p"; done
  for p in 1 2 5 10 20 30; do run "$root/config/designs/thesis-table-6-8-far.toml" "$n" "$p"; done
done
python3 - "$work" "$seeds" <<'PY'
import json, sys
work, seeds = sys.argv[1], int(sys.argv[2])
# Tables 6.7 and 6.8 (Ellum 2001, §6.2): (images, points) → [(H RMSE, V RMSE), …] (6.7: sets A and B).
THESIS = {
    ("near", 3): {1: [(0.42, 0.07), (0.04, 0.15)], 2: [(0.15, 0.04), (0.14, 0.15)],
                  5: [(0.10, 0.06), (0.05, 0.15)], 10: [(0.10, 0.07), (0.07, 0.16)]},
    ("near", 6): {1: [(0.21, 0.11)], 2: [(0.08, 0.10)], 5: [(0.05, 0.11)], 10: [(0.05, 0.11)]},
    ("far", 3): {1: [(2.57, 0.34)], 2: [(1.90, 0.82)], 5: [(0.69, 0.78)], 10: [(0.35, 0.78)],
                 20: [(0.30, 0.79)], 30: [(0.31, 0.80)]},
    ("far", 6): {1: [(2.85, 0.08)], 2: [(2.15, 0.68)], 5: [(0.69, 0.59)], 10: [(0.38, 0.59)],
                 20: [(0.32, 0.59)], 30: [(0.31, 0.59)]},
}
NAME = {"near": "thesis-table-6-7-near", "far": "thesis-table-6-8-far"}
print("| table | images | points | plan H / V [m] | Monte Carlo H / V [m] | thesis H / V [m] | thesis percentile H / V |")
print("|---|---|---|---|---|---|---|")
for (d, n), rows in THESIS.items():
    for p, thesis in rows.items():
        v = json.load(open(f"{work}/{NAME[d]}-{n}-{p}.json"))
        mc = v["monte_carlo"][0]
        seeds_ok = mc["per_seed"]
        def pct(axis, value):
            return 100.0 * sum(1 for r in seeds_ok if r[axis][2] <= value) / len(seeds_ok)
        for k, (th, tv) in enumerate(thesis):
            label = ("6.7" if d == "near" else "6.8") + (f' "{"AB"[k]}"' if len(thesis) > 1 else "")
            print(f"| {label} | {n} | {p} | {v['predicted_horizontal_rmse_m']:.2f} / {v['predicted_vertical_rmse_m']:.2f} "
                  f"| {mc['horizontal_rmse_m']:.2f} / {mc['vertical_rmse_m']:.2f} | {th:.2f} / {tv:.2f} "
                  f"| {pct('horizontal', th):.0f} / {pct('vertical', tv):.0f} |")
print()
print(f"{seeds} seeds per row; the percentile is the per cent of packmap's seeds whose RMSE is at most the thesis' one.")
PY
