#!/usr/bin/env bash
# Benchmark (not a test): the thesis' prototype tests (Ellum 2001, §6.2, Table 6.16) side by side with
# packmap. Runs benches/direct_georef_mc.sh on config/scenarios/thesis-test1.toml, -test2 and -test3
# (direct georeferencing: every target a check point, no control) over SEEDS seeds each and prints a
# Markdown table of the check-point errors pooled over the seeds and points: horizontal d_h =
# sqrt(dE² + dN²) and the signed vertical dU, each as mean, σ and RMSE, next to the thesis' values.
# The thesis made Table 6.16 with the DMC for initial values only (§6.3.3); these scenarios observe the
# DMC. benches/thesis_as_run.sh runs the thesis' own mode.
#
# usage: PACKMAP_BIN=target/release/packmap benches/thesis_table_6_16.sh [SEEDS]
#   SEEDS          seeds per test (default 50)
#   PROJECT_EXTRA  optional file of TOML lines merged into every project.toml (see direct_georef_mc.sh),
#                  e.g. "[observations]" and "gps.offset_sigma_m = [0.03, 0.03, 0.05]"
#   SCENARIO_DIR   where thesis-test{1,2,3}.toml are (default config/scenarios)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/.." && pwd)"
export PACKMAP_BIN="${PACKMAP_BIN:-$root/target/release/packmap}"
seeds="${1:-50}"
extra="${PROJECT_EXTRA:-}"
dir="${SCENARIO_DIR:-$root/config/scenarios}"
[[ -z "$extra" || -f "$extra" ]] || { echo "thesis_table_6_16: no PROJECT_EXTRA file $extra" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

for t in 1 2 3; do
  "$here/direct_georef_mc.sh" "$dir/thesis-test$t.toml" "$seeds" "$extra" > "$work/test$t.json"
done

python3 - "$work" "$seeds" "$extra" <<'PY'
import json, sys
work, seeds, extra = sys.argv[1], int(sys.argv[2]), sys.argv[3]
# Thesis Table 6.16 (Ellum 2001, §6.3): (images, points) of each test, H and V (mean, σ, RMSE).
THESIS = {
    1: {"images": 5, "points": 14, "h": (0.14, 0.11, 0.17), "v": (-0.22, 0.07, 0.23)},
    2: {"images": 7, "points": 12, "h": (0.07, 0.05, 0.09), "v": (-0.03, 0.02, 0.04)},
    3: {"images": 12, "points": 13, "h": (0.13, 0.04, 0.13), "v": (0.09, 0.02, 0.09)},
}
def f(x, d=3):
    return "–" if x is None else f"{x:.{d}f}"
def one(xs):
    return "/".join(str(x) for x in xs) if xs else "–"

runs = {t: json.load(open(f"{work}/test{t}.json")) for t in (1, 2, 3)}
print(f"## Thesis Table 6.16 vs packmap: direct georeferencing, check points pooled over {seeds} seeds")
print()
if extra:
    print(f"Project lines merged from `{extra}`.")
    print()
print("| Test | images | points | runs ok | horizontal mean [m] | σ [m] | RMSE [m] | thesis RMSE [m] "
      "| vertical mean [m] | σ [m] | RMSE [m] | thesis RMSE [m] |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for t, r in runs.items():
    th, h, v = THESIS[t], r["pooled"]["horizontal"], r["pooled"]["vertical"]
    print(f"| {t} | {one(r['photos'])} ({th['images']}) | {one(r['points'])} ({th['points']}) "
          f"| {r['runs_ok']}/{r['seeds']} "
          f"| {f(h['mean'])} | {f(h['sigma'])} | {f(h['rmse'])} | {f(th['h'][2], 2)} "
          f"| {f(v['mean'])} | {f(v['sigma'])} | {f(v['rmse'])} | {f(th['v'][2], 2)} |")
print()
print("Thesis: Table 6.16, made with the DMC for initial values only (§6.3.3); these scenarios observe the "
      "DMC (benches/thesis_as_run.sh runs the thesis' mode). Images and points: packmap's (the thesis' in brackets). Horizontal: "
      "d_h = sqrt(dE² + dN²) ≥ 0; vertical: signed dU, adjusted − known.")
print()
print("### Consistency of packmap's σ")
print()
print("| Test | error/σ E | error/σ N | error/σ U | mean dE [m] | mean dN [m] | predicted RMSE h [m] "
      "| predicted RMSE v [m] | mean σ0² | χ² passed |")
print("|---|---|---|---|---|---|---|---|---|---|")
for t, r in runs.items():
    z, m, p = r["error_over_sigma"], r["mean_error_m"], r["predicted_rmse_m"]
    chi = r["chi2_pass_fraction"]
    print(f"| {t} | {f(z['east'], 2)} | {f(z['north'], 2)} | {f(z['up'], 2)} | {f(m['east'])} | {f(m['north'])} "
          f"| {f(p['horizontal'])} | {f(p['vertical'])} | {f(r['sigma0_squared_mean'], 3)} "
          f"| {'–' if chi is None else f'{100 * chi:.0f} %'} |")
notes = []
for t, r in runs.items():
    for fl in r["failures"]["runs"][:3]:
        notes.append(f"Test {t}, seed {fl['seed']}, {fl['stage']} failed: {fl['stderr_last_line']}")
    if r["failures"]["count"] > 3:
        notes.append(f"Test {t}: {r['failures']['count'] - 3} more failed runs")
    for w in r["warnings"]:
        if "failed" not in w:
            notes.append(f"Test {t}: {w}")
if notes:
    print()
    print("### Warnings")
    print()
    for n in notes:
        print(f"- {n}")
PY
