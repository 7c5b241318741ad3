#!/usr/bin/env python3
"""Writes the bundled example trajectory pair (example_groundtruth.txt, example_estimate.txt).

The ground truth is a smooth hand-held motion, 20 s at 30 Hz, around a desk. The estimate is what
a drifting RGB-D tracker would report: a different world frame (a fixed rigid offset), slow drift in
position and heading, 2 mm white noise, timestamps jittered by up to 3 ms, and a gap of missing poses.
Pure Python, seeded: running it again writes the same files.
"""
import math
import random
import sys


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def quat_axis_angle(axis, angle):
    n = math.sqrt(sum(c * c for c in axis))
    s = math.sin(angle / 2) / n
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2))


def rotate(q, v):
    x, y, z, w = quat_mul(quat_mul(q, (v[0], v[1], v[2], 0.0)), (-q[0], -q[1], -q[2], q[3]))
    return (x, y, z)


def main(folder):
    rng = random.Random(20231214)
    rate, seconds, start = 30.0, 20.0, 1700000000.0
    frames = int(rate * seconds)
    gt, est = [], []
    offset_q = quat_axis_angle((0.2, 1.0, -0.3), 0.7)
    offset_t = (1.5, -0.4, 0.8)
    for k in range(frames):
        t = k / rate
        pos = (0.6 * math.sin(0.4 * t), 1.3 + 0.1 * math.sin(1.1 * t), 0.4 * math.sin(0.25 * t + 1.0))
        yaw = 0.5 * math.sin(0.3 * t)
        pitch = 0.15 * math.sin(0.7 * t + 0.4)
        q = quat_mul(quat_axis_angle((0, 1, 0), yaw), quat_axis_angle((1, 0, 0), pitch))
        gt.append((start + t, pos, q))

        if 300 <= k < 330:  # tracking lost for one second: no poses
            continue
        drift = (0.004 * t, -0.002 * t, 0.003 * t)
        noisy = tuple(p + d + rng.gauss(0.0, 0.002) for p, d in zip(pos, drift))
        q_est = quat_mul(q, quat_axis_angle((0, 1, 0), 0.001 * t + rng.gauss(0.0, 0.001)))
        # Express the estimate in the tracker's own world frame: est_from_gt * pose.
        p_est = tuple(a + b for a, b in zip(rotate(offset_q, noisy), offset_t))
        q_est = quat_mul(offset_q, q_est)
        jitter = rng.uniform(-0.003, 0.003)
        est.append((start + t + jitter, p_est, q_est))

    for name, rows, comment in (("example_groundtruth.txt", gt, "ground truth"),
                                ("example_estimate.txt", est, "estimate of a drifting tracker")):
        with open(f"{folder}/{name}", "w") as f:
            f.write(f"# doe example trajectory ({comment}), written by tests/data/make_example.py\n")
            f.write("# timestamp tx ty tz qx qy qz qw\n")
            for stamp, p, q in rows:
                if q[3] < 0:
                    q = tuple(-c for c in q)
                f.write("%.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f\n" % ((stamp,) + tuple(p) + tuple(q)))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
