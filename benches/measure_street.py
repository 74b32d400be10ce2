#!/usr/bin/env python3
"""A long street walk for `packmap measure`'s scaling benchmark (issue 19, item 5), written as a
simulation scenario: the demo scenario's sensors and settings (config/scenarios/demo.toml up to its
first [[points]]), with N stations 3 m apart along a straight street, each looking at a facade 41 m
away (azimuth 0° ± 4°, pitched up 6°), and targets on the facade every 5 m at heights 1, 4.5 and 8 m,
as far as the walk reaches. Each photo sees about 7 columns of targets, so every target is in about
a dozen photos and a photo overlaps its dozen neighbours on either side, however long the walk.

usage: measure_street.py N OUT.toml
"""
import math
import sys


def main():
    n, out = int(sys.argv[1]), sys.argv[2]
    here = __file__.rsplit("/", 1)[0]
    demo = open(f"{here}/../config/scenarios/demo.toml").read()
    head = demo[: demo.index("[[points]]")]
    head = head.replace('name = "demo"', f'name = "street-{n}"', 1)
    lines = [head]
    length = 3.0 * (n - 1)
    x0 = -length / 2.0
    k = 0
    x = x0 - 15.0
    while x <= x0 + length + 15.0:
        for z in (1.0, 4.5, 8.0):
            k += 1
            lines.append(
                f'[[points]]\nname = "{k}"\nrole = "check"\nenu_m = [{x:.2f}, 41.0, {z}]\n'
                "sigma_m = [0.005, 0.005, 0.005]\n"
            )
        x += 5.0
    for i in range(n):
        az = 4.0 * math.sin(i * 0.7)
        lines.append(
            f'[[stations]]\nphoto = "IMG_{i + 1:04d}"\nenu_m = [{x0 + 3.0 * i:.2f}, 0.0, 1.7]\n'
            f"roll_deg = {0.8 * math.sin(i * 1.3):.2f}\npitch_deg = 6.0\n"
            f"azimuth_deg = {az % 360.0:.2f}\n"
        )
    open(out, "w").write("\n".join(lines))


if __name__ == "__main__":
    main()
