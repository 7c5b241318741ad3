#!/usr/bin/env python3
"""An independent numpy implementation of the TUM RGB-D benchmark's trajectory metrics, written
for doe from the tools' documented definitions (associate.py, evaluate_ate.py and
evaluate_rpe.py --fixed_delta), used to check `doe eval` on random trajectory pairs.

It deliberately follows the tools' algorithms literally - O(n^2) association over all candidate
pairs, Horn's SVD alignment on numpy, the tools' binary-search closest-stamp rule - so that it is a
reference and not a second copy of doe's C++ code.
"""
import math

import numpy as np


def read_trajectory(path):
    """{stamp: [tx, ty, tz, qx, qy, qz, qw]}; '#' lines skipped, ' ', ',' and tab separate fields,
    lines with NaN skipped, repeated stamps: the later line wins (dictionary semantics)."""
    poses = {}
    with open(path) as f:
        for line in f.read().replace(",", " ").replace("\t", " ").split("\n"):
            if not line or line[0] == "#":
                continue
            values = [float(v) for v in line.split(" ") if v.strip()]
            if len(values) < 2 or any(math.isnan(v) for v in values):
                continue
            poses[values[0]] = values[1:8]
    return poses


def associate(first, second, offset=0.0, max_difference=0.02):
    candidates = sorted((abs(a - (b + offset)), a, b)
                        for a in first for b in second if abs(a - (b + offset)) < max_difference)
    free_a, free_b, matches = set(first), set(second), []
    for _, a, b in candidates:
        if a in free_a and b in free_b:
            free_a.remove(a)
            free_b.remove(b)
            matches.append((a, b))
    return sorted(matches)


def matrix_of(pose):
    t, q = np.array(pose[0:3]), np.array(pose[3:7], dtype=np.float64)
    q = q / np.linalg.norm(q)
    x, y, z, w = q
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    m = np.identity(4)
    m[:3, :3], m[:3, 3] = r, t
    return m


def stats(errors):
    e = np.asarray(errors)
    return {"rmse": float(np.sqrt(np.dot(e, e) / len(e))), "mean": float(np.mean(e)),
            "median": float(np.median(e)), "std": float(np.std(e)), "min": float(np.min(e)),
            "max": float(np.max(e))}


def ate(gt, est, offset=0.0, max_difference=0.02, align="se3"):
    matches = associate(gt, est, offset, max_difference)
    g = np.array([gt[a][0:3] for a, _ in matches]).T
    e = np.array([est[b][0:3] for _, b in matches]).T
    if align == "none":
        aligned = e
    else:
        g_mean, e_mean = g.mean(axis=1, keepdims=True), e.mean(axis=1, keepdims=True)
        gz, ez = g - g_mean, e - e_mean
        u, d, vh = np.linalg.svd(gz @ ez.T)  # cross-covariance, ground truth x estimate
        s = np.identity(3)
        if np.linalg.det(u) * np.linalg.det(vh) < 0:
            s[2, 2] = -1
        rotation = u @ s @ vh
        scale = 1.0
        if align == "sim3":
            scale = np.trace(np.diag(d) @ s) / np.sum(ez * ez)
        aligned = scale * rotation @ (e - e_mean) + g_mean
    errors = np.sqrt(np.sum((aligned - g) ** 2, axis=0))
    return len(matches), stats(errors)


def closest_index(values, t):
    lo, hi, best, best_difference = 0, len(values), 0, abs(values[0] - t)
    while lo < hi:
        mid = (lo + hi) // 2
        if abs(values[mid] - t) < best_difference:
            best, best_difference = mid, abs(values[mid] - t)
        if values[mid] == t:
            return mid
        if values[mid] > t:
            hi = mid
        else:
            lo = mid + 1
    return best


def rpe(gt, est, delta=1.0, unit="s", offset=0.0):
    gt_stamps, est_stamps = sorted(gt), sorted(est)
    index = est_stamps if unit == "s" else list(range(len(est_stamps)))
    max_gap = 2 * np.median(np.diff(gt_stamps))
    gt_m = {s: matrix_of(gt[s]) for s in gt_stamps}
    est_m = {s: matrix_of(est[s]) for s in est_stamps}
    trans, rot = [], []
    for i in range(len(est_stamps)):
        j = closest_index(index, index[i] + delta)
        if j == len(est_stamps) - 1:
            continue
        si, sj = est_stamps[i], est_stamps[j]
        gi = gt_stamps[closest_index(gt_stamps, si + offset)]
        gj = gt_stamps[closest_index(gt_stamps, sj + offset)]
        if abs(gi - (si + offset)) > max_gap or abs(gj - (sj + offset)) > max_gap:
            continue
        est_rel = np.linalg.inv(est_m[sj]) @ est_m[si]
        gt_rel = np.linalg.inv(gt_m[gj]) @ gt_m[gi]
        error = np.linalg.inv(est_rel) @ gt_rel
        trans.append(np.linalg.norm(error[:3, 3]))
        rot.append(math.degrees(math.acos(min(1.0, max(-1.0, (np.trace(error[:3, :3]) - 1) / 2)))))
    return len(trans), stats(trans), stats(rot)
