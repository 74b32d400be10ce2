#!/usr/bin/env python3
"""Synthetic Bundle Adjustment in the Large problems of a backpack walk (issue 14), written in the
BAL text format (https://grail.cs.washington.edu/projects/bal/): cameras, points, observations.

usage: bal_synthetic.py street|loop CAMERAS OUT.txt [--seed N]

- street: the walker goes down a street 1.5 m per photo, looking alternately at the left and the
  right facade (10 m away), so a camera shares points with its neighbours on the same side only:
  a long, thin reduced camera system. Every 10th photo looks ahead along the street (a backpack's
  forward camera) and sees both facades 10-28 m ahead: that ties the two sides into one block
  (without it they share no point, and `packmap bal` refuses the problem as two groups).
- loop: the same walk around a block (a circle), looking outward; the last photos see the points of
  the first ones, which closes the loop and couples the two ends.

Points lie on the facades on a 1 m × 1 m grid (0.5 … 12.5 m high). Each camera (f = 800 px,
1600 × 1200 px, k1 = k2 = 0 truth) observes the points in its field of view within 30 m, with
0.5 px Gaussian noise. The file holds perturbed initial values (0.002 rad and 0.02 m of the centre
per camera, 0.05 m per point) so that the solver has work to do; the problems are deterministic in
the seed. The centre is perturbed, not BAL's t = −Rc: a rotation error with t kept would move a
camera 4.5 km along the street by 9 m.
The problems stay out of git (benches/bal_scaling.sh writes them under target/).
"""
import math
import random
import sys

F = 800.0
HALF_W, HALF_H = 800.0, 600.0
RANGE = 30.0
STEP = 1.5
OFFSET = 10.0


def rodrigues(r):
    """Rotation matrix of an angle-axis vector (BAL's camera rotation)."""
    th = math.sqrt(sum(x * x for x in r))
    if th < 1e-15:
        return [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    k = [x / th for x in r]
    c, s, v = math.cos(th), math.sin(th), 1 - math.cos(th)
    return [
        [c + k[0] * k[0] * v, k[0] * k[1] * v - k[2] * s, k[0] * k[2] * v + k[1] * s],
        [k[1] * k[0] * v + k[2] * s, c + k[1] * k[1] * v, k[1] * k[2] * v - k[0] * s],
        [k[2] * k[0] * v - k[1] * s, k[2] * k[1] * v + k[0] * s, c + k[2] * k[2] * v],
    ]


def angle_axis(m):
    """Angle-axis vector of a rotation matrix, through its unit quaternion (Shepperd's method), so
    that angles near π (a camera looking back along the street) come out right."""
    tr = m[0][0] + m[1][1] + m[2][2]
    if tr > max(m[0][0], m[1][1], m[2][2]):
        w = math.sqrt(1 + tr) / 2
        x, y, z = (m[2][1] - m[1][2]) / (4 * w), (m[0][2] - m[2][0]) / (4 * w), (m[1][0] - m[0][1]) / (4 * w)
    elif m[0][0] >= m[1][1] and m[0][0] >= m[2][2]:
        x = math.sqrt(1 + m[0][0] - m[1][1] - m[2][2]) / 2
        w, y, z = (m[2][1] - m[1][2]) / (4 * x), (m[0][1] + m[1][0]) / (4 * x), (m[0][2] + m[2][0]) / (4 * x)
    elif m[1][1] >= m[2][2]:
        y = math.sqrt(1 + m[1][1] - m[0][0] - m[2][2]) / 2
        w, x, z = (m[0][2] - m[2][0]) / (4 * y), (m[0][1] + m[1][0]) / (4 * y), (m[1][2] + m[2][1]) / (4 * y)
    else:
        z = math.sqrt(1 + m[2][2] - m[0][0] - m[1][1]) / 2
        w, x, y = (m[1][0] - m[0][1]) / (4 * z), (m[0][2] + m[2][0]) / (4 * z), (m[1][2] + m[2][1]) / (4 * z)
    if w < 0:
        w, x, y, z = -w, -x, -y, -z
    s = math.sqrt(x * x + y * y + z * z)
    if s < 1e-15:
        return [0.0, 0.0, 0.0]
    th = 2 * math.atan2(s, w)
    return [th * x / s, th * y / s, th * z / s]


def look(centre, direction):
    """BAL camera (R, t) at `centre` looking along horizontal `direction`: the camera looks down
    its −z axis with y up."""
    dx, dy = direction
    n = math.hypot(dx, dy)
    back = [-dx / n, -dy / n, 0.0]  # camera +z points away from the view
    up = [0.0, 0.0, 1.0]
    right = [up[1] * back[2] - up[2] * back[1], up[2] * back[0] - up[0] * back[2], up[0] * back[1] - up[1] * back[0]]
    r = [right, up, back]  # rows: world → camera
    t = [-sum(r[i][j] * centre[j] for j in range(3)) for i in range(3)]
    return r, t


def walk(kind, cameras):
    """Camera centres and viewing directions, and the facade points."""
    poses, points = [], []
    if kind == "street":
        length = cameras * STEP + 20
        for i in range(cameras):
            x = i * STEP
            side = 1 if i % 2 == 0 else -1
            poses.append(([x, 0.0, 1.6], (1.0, 0.0) if i % 10 == 9 else (0.0, side)))
        for y in (OFFSET, -OFFSET):
            for k in range(int(length) + 20):
                for h in range(13):
                    points.append([k - 10.0, y, 0.5 + h])
    else:
        radius = cameras * STEP / (2 * math.pi)
        for i in range(cameras):
            a = 2 * math.pi * i / cameras
            poses.append(([radius * math.cos(a), radius * math.sin(a), 1.6], (math.cos(a), math.sin(a))))
        outer = radius + OFFSET
        n = int(2 * math.pi * outer)
        for k in range(n):
            a = 2 * math.pi * k / n
            for h in range(13):
                points.append([outer * math.cos(a), outer * math.sin(a), 0.5 + h])
    return poses, points


def main():
    args = sys.argv[1:]
    if len(args) < 3 or args[0] not in ("street", "loop"):
        sys.exit(__doc__)
    kind, cameras, out = args[0], int(args[1]), args[2]
    seed = int(args[args.index("--seed") + 1]) if "--seed" in args else 1
    rng = random.Random(seed)
    poses, points = walk(kind, cameras)
    cams = [look(c, d) for c, d in poses]
    # Index points by facade position so each camera only looks near itself.
    grid = {}
    for j, p in enumerate(points):
        grid.setdefault((int(p[0] // 10), int(p[1] // 10)), []).append(j)
    obs, used = [], {}
    for i, (c, _) in enumerate(poses):
        r, t = cams[i]
        gx, gy = int(c[0] // 10), int(c[1] // 10)
        for dx in range(-4, 5):
            for dy in range(-4, 5):
                for j in grid.get((gx + dx, gy + dy), ()):
                    p = points[j]
                    if math.dist(p, c) > RANGE:
                        continue
                    q = [sum(r[a][b] * p[b] for b in range(3)) + t[a] for a in range(3)]
                    if q[2] >= -1.0:
                        continue
                    u, v = -F * q[0] / q[2], -F * q[1] / q[2]
                    if abs(u) > HALF_W or abs(v) > HALF_H:
                        continue
                    used.setdefault(j, len(used))
                    obs.append((i, used[j], u + rng.gauss(0, 0.5), v + rng.gauss(0, 0.5)))
    kept = sorted(used, key=used.get)
    seen = {i for i, _, _, _ in obs}
    if len(seen) != len(cams):
        sys.exit(f"{len(cams) - len(seen)} cameras see no point: not a valid problem")
    # Points seen by one camera only carry no information: drop them.
    count = [0] * len(kept)
    for o in obs:
        count[o[1]] += 1
    remap, new = {}, []
    for k, j in enumerate(kept):
        if count[k] >= 2:
            remap[k] = len(new)
            new.append(points[j])
    obs = [(i, remap[k], u, v) for i, k, u, v in obs if k in remap]
    obs.sort(key=lambda o: (o[0], o[1]))
    with open(out, "w") as f:
        f.write(f"{len(cams)} {len(new)} {len(obs)}\n")
        for i, j, u, v in obs:
            f.write(f"{i} {j} {u:.6f} {v:.6f}\n")
        for (r, _), (c, _) in zip(cams, poses):
            w = angle_axis(r)
            w = [x + rng.gauss(0, 0.002) for x in w]
            c = [x + rng.gauss(0, 0.02) for x in c]
            rw = rodrigues(w)
            t = [-sum(rw[a][b] * c[b] for b in range(3)) for a in range(3)]
            for x in w + t + [F, 0.0, 0.0]:
                f.write(f"{x:.12e}\n")
        for p in new:
            for x in p:
                f.write(f"{x + rng.gauss(0, 0.05):.12e}\n")
    print(f"{kind} {len(cams)} cameras, {len(new)} points, {len(obs)} observations -> {out}")


if __name__ == "__main__":
    main()
