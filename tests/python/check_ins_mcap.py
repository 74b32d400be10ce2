#!/usr/bin/env python3
"""Independent check of the SPAN (INS) records of an MCAP file with the Python `mcap` package (issue 33,
recording.md §1.5 "INS"): every /ins/* message passes its channel's JSON Schema (jsonschema, Draft
2020-12), and the script reports, per topic, the count, the first record's values and what a reader
checks independently of packmap: the /ins/pose quaternion is a unit quaternion whose rotated vehicle up
axis is the ellipsoid normal at the record's latitude and longitude (for roll = pitch = 0; in general
within the tilt), and its position is the WGS84 ECEF of latitude, longitude and height.

usage: check_ins_mcap.py FILE.mcap
Prints one JSON object; exits 1 with a message on the first violation.
"""

import json
import math
import sys

import jsonschema
from mcap.reader import make_reader

A = 6378137.0
F = 1.0 / 298.257223563
E2 = F * (2.0 - F)


def fail(message):
    print(f"check_ins_mcap: {message}", file=sys.stderr)
    sys.exit(1)


def ecef(lat_deg, lon_deg, h):
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    n = A / math.sqrt(1.0 - E2 * math.sin(lat) ** 2)
    return (
        (n + h) * math.cos(lat) * math.cos(lon),
        (n + h) * math.cos(lat) * math.sin(lon),
        (n * (1.0 - E2) + h) * math.sin(lat),
    )


def rotate(q, v):
    """Rotate v by the unit quaternion q = (x, y, z, w)."""
    x, y, z, w = q
    # v' = v + 2 w (u × v) + 2 u × (u × v), u = (x, y, z)
    ux = (y * v[2] - z * v[1], z * v[0] - x * v[2], x * v[1] - y * v[0])
    uux = (y * ux[2] - z * ux[1], z * ux[0] - x * ux[2], x * ux[1] - y * ux[0])
    return tuple(v[i] + 2.0 * w * ux[i] + 2.0 * uux[i] for i in range(3))


def main():
    if len(sys.argv) != 2:
        fail("usage: check_ins_mcap.py FILE.mcap")
    counts, first, validators = {}, {}, {}
    pva_by_time = {}
    pose_checks = 0
    max_tilt_error = 0.0
    with open(sys.argv[1], "rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            if not channel.topic.startswith("/ins/"):
                continue
            record = json.loads(message.data)
            if schema.id not in validators:
                validators[schema.id] = jsonschema.Draft202012Validator(json.loads(schema.data))
            errors = list(validators[schema.id].iter_errors(record))
            if errors:
                fail(f"{channel.topic}: {errors[0].message}")
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            first.setdefault(channel.topic, record)
            key = (record["gps_week"], record["gps_seconds"], record["host_time_ns"])
            if channel.topic == "/ins/pva":
                pva_by_time[key] = record
            if channel.topic == "/ins/pose":
                pva = pva_by_time.get(key)
                if pva is None:
                    fail(f"/ins/pose at {key} has no /ins/pva before it")
                o = record["pose"]["orientation"]
                q = (o["x"], o["y"], o["z"], o["w"])
                if abs(sum(c * c for c in q) - 1.0) > 1e-12:
                    fail(f"/ins/pose at {key}: quaternion norm {sum(c * c for c in q)}")
                p = record["pose"]["position"]
                want = ecef(pva["latitude_deg"], pva["longitude_deg"], pva["height_m"])
                if max(abs(p[k] - want[i]) for i, k in enumerate("xyz")) > 1e-6:
                    fail(f"/ins/pose at {key}: position {p} vs {want}")
                lat, lon = math.radians(pva["latitude_deg"]), math.radians(pva["longitude_deg"])
                normal = (math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon), math.sin(lat))
                up = rotate(q, (0.0, 0.0, 1.0))
                angle = math.degrees(math.acos(max(-1.0, min(1.0, sum(u * n for u, n in zip(up, normal))))))
                # The vehicle's up axis is tilted from the normal by acos(cos roll · cos pitch).
                tilt = math.degrees(math.acos(math.cos(math.radians(pva["roll_deg"])) * math.cos(math.radians(pva["pitch_deg"]))))
                max_tilt_error = max(max_tilt_error, abs(angle - tilt))
                pose_checks += 1
    print(json.dumps({"counts": counts, "first": first, "pose_checks": pose_checks,
                      "max_tilt_error_deg": max_tilt_error}))


if __name__ == "__main__":
    main()
