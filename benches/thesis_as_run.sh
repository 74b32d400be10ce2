#!/usr/bin/env bash
# Benchmark (not a test): the thesis' Table 6.16 as the thesis ran it (Ellum 2001, §6.3.3): the DMC
# angles for initial values only, the GPS positions and the images defining the solution, each test's
# GPS offset the mean of Tables 6.10–6.12 and its noise their σ, the DMC noise the σ of Tables
# 6.13–6.15. Runs `packmap plan --scenario S --monte-carlo SEEDS --json` on each
# config/scenarios/thesis-as-run-test{1,2,3}.toml and prints a Markdown table: packmap's check-point
# errors pooled over the seeds and points (horizontal d_h = √(dE²+dN²) and signed vertical dU, each mean,
# σ, RMSE) beside Table 6.16, the plan's predicted RMSE, and the percentile of the thesis' own RMSE among
# packmap's per-seed RMSEs (the thesis' one test is one draw: a percentile below 2.5 or above 97.5 says
# it is not a plausible draw of packmap's model of that test).
#
# usage: PACKMAP_BIN=target/release/packmap benches/thesis_as_run.sh [SEEDS] [SCENARIO_PREFIX]
#   SEEDS            seeds per test (default 100)
#   SCENARIO_PREFIX  the scenarios are PREFIX{1,2,3}.toml (default config/scenarios/thesis-as-run-test)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/.." && pwd)"
bin="${PACKMAP_BIN:-$root/target/release/packmap}"
seeds="${1:-100}"
prefix="${2:-$root/config/scenarios/thesis-as-run-test}"
[[ -x "$bin" ]] || { echo "thesis_as_run: no packmap binary at $bin (set PACKMAP_BIN)" >&2; exit 2; }
[[ "$seeds" =~ ^[1-9][0-9]*$ ]] || { echo "thesis_as_run: SEEDS must be a positive integer, got '$seeds'" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
for t in 1 2 3; do
  [[ -f "$prefix$t.toml" ]] || { echo "thesis_as_run: no scenario $prefix$t.toml" >&2; exit 2; }
  # A target every design meets: no change is tried, only the prediction and its Monte Carlo are wanted.
  "$bin" plan --scenario "$prefix$t.toml" --target 1e9,1e9 --monte-carlo "$seeds" --json > "$work/test$t.json"
done

python3 - "$work" "$seeds" "$prefix" <<'PY'
import json, math, sys
work, seeds, prefix = sys.argv[1], int(sys.argv[2]), sys.argv[3]
# Table 6.16 (Ellum 2001, §6.3): images, points, H (mean, σ, RMSE), V (mean, σ, RMSE).
THESIS = {
    1: (5, 14, (0.14, 0.11, 0.17), (-0.22, 0.07, 0.23)),
    2: (7, 12, (0.07, 0.05, 0.09), (-0.03, 0.02, 0.04)),
    3: (12, 13, (0.13, 0.04, 0.13), (0.09, 0.02, 0.09)),
}
def pooled(rows, axis):
    """mean, σ and RMSE over every seed's points, from each seed's (mean, σ, RMSE) and n."""
    n = sum(r["check_points"] for r in rows)
    mean = sum(r["check_points"] * r[axis][0] for r in rows) / n
    ms = sum(r["check_points"] * r[axis][2] ** 2 for r in rows) / n
    return mean, math.sqrt(max(ms - mean * mean, 0.0) * n / max(n - 1, 1)), math.sqrt(ms)
def percentile(rows, axis, k, value):
    """Per cent of seeds whose statistic k (0 mean, 2 RMSE) is at most value."""
    return 100.0 * sum(1 for r in rows if r[axis][k] <= value) / len(rows)
print(f"| Test | images | points | seeds ok | packmap H mean / σ / RMSE [m] | thesis H | plan H | "
      f"H RMSE percentile | packmap V mean / σ / RMSE [m] | thesis V | plan V | V RMSE percentile |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for t in (1, 2, 3):
    v = json.load(open(f"{work}/test{t}.json"))
    mc = v["monte_carlo"][0]
    rows = mc["per_seed"]
    imgs, pts, th, tv = THESIS[t]
    h, u = pooled(rows, "horizontal"), pooled(rows, "vertical")
    f3 = lambda x: "/".join(f"{a:.3f}" for a in x)
    f2 = lambda x: "/".join(f"{a:.2f}" for a in x)
    print(f"| {t} | {v['photos']} ({imgs}) | {v['check_points']} ({pts}) | {mc['seeds']}/{mc['seeds'] + mc['failed']} "
          f"| {f3(h)} | {f2(th)} | {v['predicted_horizontal_rmse_m']:.3f} | {percentile(rows, 'horizontal', 2, th[2]):.0f} "
          f"| {f3(u)} | {f2(tv)} | {v['predicted_vertical_rmse_m']:.3f} | {percentile(rows, 'vertical', 2, tv[2]):.0f} |")
print()
print(f"{seeds} seeds per test; scenarios {prefix}{{1,2,3}}.toml; images and points: packmap's (the thesis' "
      "in brackets). Percentile: the per cent of packmap's seeds whose RMSE is at most the thesis' one.")
for t in (1, 2, 3):
    v = json.load(open(f"{work}/test{t}.json"))
    for f in v["monte_carlo"][0]["failures"][:3]:
        print(f"Test {t}, seed {f['seed']} failed: {f['error']}")
PY
