#!/usr/bin/env bash
# Benchmark (not a test; issue 19, item 5): `packmap measure` on rendered street walks of growing
# length (benches/measure_street.py), and on the demo's 12 photos. For each: photos, the photo pairs
# that overlap (the matching compares only those), detections, and the seconds of the detection (image
# decode and centring, in parallel over THREADS), of the matching and of the verifying adjustment, with
# the matching's time per overlapping pair: linear growth keeps it flat. Also the recall and the
# centring RMS against images/targets.csv.
#
# usage: benches/measure_scaling.sh [THREADS] [SIZES...]    (default: 2 threads; 50 100 200 500)
# needs: python3, a release build (built here).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/.." && pwd)"
threads="${1:-2}"
shift || true
sizes=("${@:-50 100 200 500}")
read -r -a sizes <<< "${sizes[*]}"
target="${CARGO_TARGET_DIR:-$root/target}"
work="$target/measure_scaling"
mkdir -p "$work"
(cd "$root" && cargo build --release --quiet --bin packmap)
bin="$target/release/packmap"

# prepare DIR SCENARIO: simulate with photos, post-process for the exposures, drop the simulated clicks.
prepare() {
  local dir="$1" scenario="$2"
  if [ ! -f "$dir/out/exposures.csv" ]; then
    rm -rf "$dir"
    "$bin" simulate --scenario "$scenario" --images -o "$dir" > /dev/null
    "$bin" postprocess --project "$dir/project.toml" -o "$dir/out" --allow-drop > /dev/null 2>&1 || true
  fi
  rm -f "$dir/measurements.csv"
}

score() {
  python3 - "$1/images/targets.csv" "$1/measurements.csv" <<'PY'
import csv, math, sys
truth = {(r["photo"], r["point"]): (float(r["x_px"]), float(r["y_px"])) for r in csv.DictReader(open(sys.argv[1]))}
err, wrong = [], 0
for r in csv.DictReader(open(sys.argv[2])):
    t = truth.get((r["photo"], r["point"]))
    e = math.hypot(float(r["x_px"]) - t[0], float(r["y_px"]) - t[1]) if t else 1e9
    if e > 1.0:
        wrong += 1
    else:
        err.append(e)
print(f"{len(err) / len(truth):.4f} {math.sqrt(sum(e * e for e in err) / max(len(err), 1)):.4f} {wrong}")
PY
}

printf '%-12s %6s %7s %6s %9s %9s %9s %9s %12s %7s %8s %6s\n' walk photos pairs dets detect_s match_s verify_s total_s "match_ms/pr" recall rms_px wrong
run() {
  local name="$1" dir="$2"
  local json
  json=$("$bin" measure --project "$dir/project.toml" --from "$dir/out" --threads "$threads" --json)
  read -r recall rms wrong <<< "$(score "$dir")"
  python3 - "$name" "$json" "$recall" "$rms" "$wrong" <<'PY'
import json, sys
name, s = sys.argv[1], json.loads(sys.argv[2])
d, m, v = s["seconds_detect"], s["seconds_match"], s["seconds_verify"]
print(f"{name:<12} {s['photos']:>6} {s['photo_pairs']:>7} {s['detections']:>6} {d:>9.2f} {m:>9.3f} {v:>9.2f} {d + m + v:>9.2f} "
      f"{1000 * m / max(s['photo_pairs'], 1):>12.3f} {sys.argv[3]:>7} {sys.argv[4]:>8} {sys.argv[5]:>6}")
PY
}

prepare "$work/demo" "$root/config/scenarios/demo.toml"
run demo "$work/demo"
for n in "${sizes[@]}"; do
  python3 "$here/measure_street.py" "$n" "$work/street-$n.toml"
  prepare "$work/street-$n" "$work/street-$n.toml"
  run "street-$n" "$work/street-$n"
done
