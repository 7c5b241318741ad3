#!/usr/bin/env python3
"""Checks `doe eval --json` against tum_reference.py on seeded random trajectory pairs: jittered
and offset timestamps, missing poses, different rates, far-apart world frames, NaN lines, both RPE
units and all three alignments; and `doe eval --convention evo` against evo_reference.py on every
case with SE(3) alignment and no NaN lines. Exit 0 if every figure agrees within 1e-6 (m and deg), 1 if not,
77 (ctest: skipped) if numpy is missing.

usage: check_tum_agreement.py DOE_BINARY [--cases N] [--seed S]
"""
import argparse
import json
import math
import os
import random
import subprocess
import sys
import tempfile

try:
    import numpy as np  # noqa: F401
except ImportError:
    print("numpy is not installed for", sys.executable, "- run tools/setup.sh; skipping")
    sys.exit(77)

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import evo_reference  # noqa: E402
import tum_reference as ref  # noqa: E402

TOLERANCE = 1e-6


def random_quaternion(rng):
    q = [rng.gauss(0, 1) for _ in range(4)]
    n = math.sqrt(sum(c * c for c in q))
    return [c / n for c in q]


def smooth_trajectory(rng, stamps):
    a = [rng.uniform(0.2, 2.0) for _ in range(3)]
    w = [rng.uniform(0.1, 1.5) for _ in range(6)]
    rows = []
    for t in stamps:
        u = t - stamps[0]
        p = [a[k] * math.sin(w[k] * u + k) for k in range(3)]
        angles = [0.6 * math.sin(w[3 + k] * u + 2 * k) for k in range(3)]
        # roll-pitch-yaw to quaternion
        cr, sr = math.cos(angles[0] / 2), math.sin(angles[0] / 2)
        cp, sp = math.cos(angles[1] / 2), math.sin(angles[1] / 2)
        cy, sy = math.cos(angles[2] / 2), math.sin(angles[2] / 2)
        q = [sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
             cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy]
        rows.append((t, p, q))
    return rows


def perturb(rng, rows, world_shift):
    """An estimate: noise on every pose, then the whole trajectory in another world frame."""
    shift_q = random_quaternion(rng)
    shift_t = [rng.uniform(-world_shift, world_shift) for _ in range(3)]
    sm = ref.matrix_of(shift_t + shift_q)
    out = []
    for t, p, q in rows:
        m = ref.matrix_of([c + rng.gauss(0, 0.01) for c in p] +
                          [c + rng.gauss(0, 0.01) for c in q])
        m = sm @ m
        rot = m[:3, :3]
        # matrix -> quaternion (largest-diagonal branch)
        tr = rot.trace()
        if tr > 0:
            s = math.sqrt(tr + 1.0) * 2
            qq = [(rot[2, 1] - rot[1, 2]) / s, (rot[0, 2] - rot[2, 0]) / s, (rot[1, 0] - rot[0, 1]) / s, s / 4]
        elif rot[0, 0] > rot[1, 1] and rot[0, 0] > rot[2, 2]:
            s = math.sqrt(1.0 + rot[0, 0] - rot[1, 1] - rot[2, 2]) * 2
            qq = [s / 4, (rot[0, 1] + rot[1, 0]) / s, (rot[0, 2] + rot[2, 0]) / s, (rot[2, 1] - rot[1, 2]) / s]
        elif rot[1, 1] > rot[2, 2]:
            s = math.sqrt(1.0 + rot[1, 1] - rot[0, 0] - rot[2, 2]) * 2
            qq = [(rot[0, 1] + rot[1, 0]) / s, s / 4, (rot[1, 2] + rot[2, 1]) / s, (rot[0, 2] - rot[2, 0]) / s]
        else:
            s = math.sqrt(1.0 + rot[2, 2] - rot[0, 0] - rot[1, 1]) * 2
            qq = [(rot[0, 2] + rot[2, 0]) / s, (rot[1, 2] + rot[2, 1]) / s, s / 4, (rot[1, 0] - rot[0, 1]) / s]
        out.append((t, list(m[:3, 3]), qq))
    return out


def write(path, rows, nan_lines=0, rng=None):
    with open(path, "w") as f:
        f.write("# timestamp tx ty tz qx qy qz qw\n")
        for t, p, q in rows:
            f.write("%.6f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n" % tuple([t] + list(p) + list(q)))
        for _ in range(nan_lines):
            f.write("%.6f nan 0 0 0 0 0 1\n" % rng.uniform(rows[0][0], rows[-1][0]))


def make_case(rng, k):
    kind = k % 6
    start = rng.choice([0.0, 1305031102.0, 1700000000.5])
    gt_rate = 100.0 if kind == 3 else 30.0
    seconds = rng.uniform(4.0, 12.0)
    gt_stamps = [start + i / gt_rate + rng.uniform(-0.002, 0.002) for i in range(int(seconds * gt_rate))]
    est_stamps = [start + i / 30.0 + rng.uniform(-0.008, 0.008) for i in range(int(seconds * 30))]
    time_offset = 0.0
    if kind == 2:  # the estimate's clock is far off; the --offset flag brings it back
        time_offset = rng.choice([-50.0, 120.0])
    # Both follow one motion (the same seeded curve), sampled at their own stamps.
    gt = smooth_trajectory(random.Random(k), gt_stamps)
    est_true = smooth_trajectory(random.Random(k), est_stamps)
    est = perturb(rng, est_true, world_shift=1000.0 if kind == 4 else 3.0)
    if kind in (1, 5):  # missing poses: a gap and random drops
        gap0 = rng.randrange(len(est) // 2)
        est = [r for i, r in enumerate(est) if not (gap0 <= i < gap0 + 20) and rng.random() > 0.15]
    est = [(t - time_offset, p, q) for t, p, q in est]
    flags = {"delta": rng.choice([1.0, 0.5, 2.0]), "unit": "s", "align": "se3", "offset": time_offset}
    if kind == 5:
        flags.update(unit="f", delta=float(rng.choice([1, 3, 10])))
    if k % 4 == 1:
        flags["align"] = "sim3"
    if k % 7 == 3:
        flags["align"] = "none"
    return gt, est, flags


def real_cases(rng, path):
    """The real fr1/xyz motion-capture trajectory (100 Hz) against a 30 Hz noisy estimate of it."""
    poses = ref.read_trajectory(path)
    stamps = sorted(poses)
    gt = [(t, poses[t][0:3], poses[t][3:7]) for t in stamps]
    out = []
    for flags in ({"delta": 1.0, "unit": "s", "align": "se3", "offset": 0.0},
                  {"delta": 1.0, "unit": "f", "align": "sim3", "offset": 0.0}):
        picked = [gt[i] for i in range(0, len(gt), 3)]
        est = perturb(rng, [(t + rng.uniform(-0.005, 0.005), p, q) for t, p, q in picked], world_shift=2.0)
        out.append((gt, est, flags))
    return out


def compare(name, ours, reference, failures):
    difference = abs(ours - reference)
    if not difference <= TOLERANCE:
        failures.append(f"{name}: doe {ours!r} vs reference {reference!r} (difference {difference:.3g})")
    return difference


def compare_eval(label, ours, pairs, ate, rpe_pairs, trans, rot, failures):
    """Every figure of one `doe eval --json` against a reference's; the largest difference."""
    if ours["pairs"] != pairs:
        failures.append(f"{label}ATE pairs: doe {ours['pairs']} vs reference {pairs}")
    if ours["rpe"]["pairs"] != rpe_pairs:
        failures.append(f"{label}RPE pairs: doe {ours['rpe']['pairs']} vs reference {rpe_pairs}")
    worst = 0.0
    for key, value in ate.items():
        worst = max(worst, compare(f"{label}ate.{key}", ours["ate"][key], value, failures))
    for key, value in trans.items():
        worst = max(worst, compare(f"{label}rpe.trans_{key}", ours["rpe"]["trans_" + key], value, failures))
    for key, value in rot.items():
        worst = max(worst, compare(f"{label}rpe.rot_{key}_deg", ours["rpe"][f"rot_{key}_deg"], value, failures))
    return worst


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("doe")
    parser.add_argument("--cases", type=int, default=36)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--shared", help="the shared assets folder; adds cases on a real TUM ground truth")
    args = parser.parse_args()
    rng = random.Random(args.seed)
    cases = [make_case(rng, k) for k in range(args.cases)]
    real = os.path.join(args.shared or "", "data/tum_fr1_xyz/groundtruth.txt")
    if args.shared and os.path.exists(real):
        cases += real_cases(rng, real)
    else:
        print("no real TUM ground truth at", real, "- only synthetic cases")
    worst, failures, evo_cases = 0.0, [], 0
    with tempfile.TemporaryDirectory() as folder:
        for k, (gt_rows, est_rows, flags) in enumerate(cases):
            gt_path, est_path = f"{folder}/gt{k}.txt", f"{folder}/est{k}.txt"
            write(gt_path, gt_rows, nan_lines=k % 3, rng=rng)
            write(est_path, est_rows)
            command = [args.doe, "eval", gt_path, est_path, "--json", "--delta", repr(flags["delta"]),
                       "--delta-unit", flags["unit"], "--align", flags["align"],
                       "--offset", repr(flags["offset"])]
            run = subprocess.run(command, capture_output=True, text=True)
            if run.returncode != 0:
                failures.append(f"case {k}: {' '.join(command)} exited {run.returncode}: {run.stderr}")
                continue
            ours = json.loads(run.stdout)
            gt, est = ref.read_trajectory(gt_path), ref.read_trajectory(est_path)
            pairs, ate = ref.ate(gt, est, flags["offset"], 0.02, flags["align"])
            rpe_pairs, trans, rot = ref.rpe(gt, est, flags["delta"], flags["unit"], flags["offset"])
            case_failures = []
            worst = max(worst, compare_eval("", ours, pairs, ate, rpe_pairs, trans, rot, case_failures))
            if flags["align"] == "se3" and k % 3 == 0:
                evo_delta = int(flags["delta"]) if flags["unit"] == "f" else 1
                command = [args.doe, "eval", gt_path, est_path, "--json", "--convention", "evo",
                           "--delta", str(evo_delta), "--offset", repr(flags["offset"])]
                run = subprocess.run(command, capture_output=True, text=True)
                if run.returncode != 0:
                    case_failures.append(f"{' '.join(command)} exited {run.returncode}: {run.stderr}")
                else:
                    ours = json.loads(run.stdout)
                    g, e = evo_reference.read_trajectory(gt_path), evo_reference.read_trajectory(est_path)
                    evo_pairs, evo_ate = evo_reference.ape(g, e, 0.01, flags["offset"])
                    evo_rpe_pairs, evo_trans, evo_rot = evo_reference.rpe(g, e, evo_delta, 0.01, flags["offset"])
                    worst = max(worst, compare_eval("evo ", ours, evo_pairs, evo_ate, evo_rpe_pairs, evo_trans,
                                                    evo_rot, case_failures))
                    evo_cases += 1
                    print(f"case {k:2d} evo  delta {evo_delta} f offset {flags['offset']:g}: {evo_pairs} APE pairs, "
                          f"{evo_rpe_pairs} RPE pairs, APE rmse {evo_ate['rmse']:.6f} m")
            failures += [f"case {k} ({flags}): {f}" for f in case_failures]
            print(f"case {k:2d} {flags['align']:4s} delta {flags['delta']:g} {flags['unit']} offset "
                  f"{flags['offset']:g}: {pairs} ATE pairs, {rpe_pairs} RPE pairs, ATE rmse {ate['rmse']:.6f} m, "
                  f"RPE rmse {trans['rmse']:.6f} m {rot['rmse']:.6f} deg")
    print(f"largest difference over {len(cases)} cases ({evo_cases} also with the evo convention): {worst:.3g} "
          f"(tolerance {TOLERANCE:g})")
    if evo_cases == 0:
        failures.append("no case ran with the evo convention")
    for f in failures:
        print("FAIL", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
