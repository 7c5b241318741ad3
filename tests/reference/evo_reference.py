#!/usr/bin/env python3
"""An independent numpy implementation of evo's trajectory metrics (github.com/MichaelGrupp/evo:
evo_ape tum -a and evo_rpe tum with its defaults), written for doe from evo's documented definitions,
used to check `doe eval --convention evo` where evo itself cannot be installed. The interop test
(tests/interop/evo_agreement.py) checks doe against evo itself.

- association (evo.core.sync): each stamp of the shorter trajectory (the estimate when both are as
  long) takes the closest stamp of the other (numpy argmin), kept if at most max_diff (0.01 s) away;
- APE: Umeyama alignment of the estimate's positions onto the reference (no scale), then the
  translational error of every associated pose;
- RPE: the consecutive pairs (0, d), (d, 2d), ... of the associated poses (delta in frames), error
  E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j); its translation norm and rotation angle in degrees.
"""
import math

import numpy as np

import tum_reference


def read_trajectory(path):
    """(stamps, poses) in file order, as evo's file_interface reads a TUM file."""
    poses = tum_reference.read_trajectory(path)  # the generated files hold no NaN or repeated stamps
    stamps = sorted(poses)
    return np.array(stamps), [tum_reference.matrix_of(poses[s]) for s in stamps]


def associate(ref_stamps, est_stamps, max_diff=0.01, offset=0.0):
    """Index pairs (ref, est) in the shorter trajectory's order."""
    est_longer = len(est_stamps) > len(ref_stamps)
    short, long = (ref_stamps, est_stamps.copy()) if est_longer else (est_stamps, ref_stamps.copy())
    long += offset if est_longer else -offset
    pairs = []
    for s, stamp in enumerate(short):
        diffs = np.abs(long - stamp)
        k = int(np.argmin(diffs))
        if diffs[k] <= max_diff:
            pairs.append((s, k) if est_longer else (k, s))
    return pairs


def umeyama(source, target):
    """Rotation r and translation t minimising |target - (r source + t)| (3 x n arrays)."""
    mu_s, mu_t = source.mean(axis=1, keepdims=True), target.mean(axis=1, keepdims=True)
    sigma = (target - mu_t) @ (source - mu_s).T / source.shape[1]
    u, _, vh = np.linalg.svd(sigma)
    s = np.identity(3)
    if np.linalg.det(u) * np.linalg.det(vh) < 0:
        s[2, 2] = -1
    r = u @ s @ vh
    return r, mu_t - r @ mu_s


def ape(ref, est, max_diff=0.01, offset=0.0):
    pairs = associate(ref[0], est[0], max_diff, offset)
    g = np.array([ref[1][a][:3, 3] for a, _ in pairs]).T
    e = np.array([est[1][b][:3, 3] for _, b in pairs]).T
    r, t = umeyama(e, g)
    errors = np.linalg.norm(r @ e + t - g, axis=0)
    return len(pairs), tum_reference.stats(errors)


def rpe(ref, est, delta=1, max_diff=0.01, offset=0.0):
    pairs = associate(ref[0], est[0], max_diff, offset)
    ids = list(range(0, len(pairs), delta))
    trans, rot = [], []
    for i, j in zip(ids, ids[1:]):
        q_rel = np.linalg.inv(ref[1][pairs[i][0]]) @ ref[1][pairs[j][0]]
        p_rel = np.linalg.inv(est[1][pairs[i][1]]) @ est[1][pairs[j][1]]
        error = np.linalg.inv(q_rel) @ p_rel
        trans.append(np.linalg.norm(error[:3, 3]))
        rot.append(math.degrees(math.acos(min(1.0, max(-1.0, (np.trace(error[:3, :3]) - 1) / 2)))))
    return len(trans), tum_reference.stats(trans), tum_reference.stats(rot)
