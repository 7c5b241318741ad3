#!/usr/bin/env python3
"""evo as a real client of doe's files: installs evo from PyPI into a virtual environment under the
build folder, renders a dataset, tracks it with `doe track`, runs `evo_ape tum -a` and `evo_rpe tum`
(delta 1 frame; translation, and rotation with -r angle_deg) on its groundtruth.txt and trajectory.txt,
and checks every figure doe eval shares with them to 1e-6 (m, deg):
- `doe eval --convention evo`: ATE and RPE (rmse, mean, median, std, min, max and the pair counts);
- `doe eval` (the TUM convention): the ATE, which is the same on a rendered dataset's shared stamps.
The TUM tools' RPE drops the pair that ends on the last pose, evo keeps it, so their RPE figures
differ by design; that is what --convention evo is for.

Exit 0 when all agree, 1 when not, 77 (ctest: skipped) when no package registry is reachable.

usage: evo_agreement.py DOE_BINARY --scenes DIR --work DIR
"""
import argparse
import io
import json
import os
import subprocess
import sys
import urllib.error
import urllib.request
import venv
import zipfile

TOLERANCE = 1e-6
EVO_REQUIREMENT = "evo>=1.20,<2"
STATISTICS = ("rmse", "mean", "median", "std", "min", "max")


def registry_reachable():
    """The index pip will use (PIP_INDEX_URL or PyPI's), asked for evo's page within 15 s."""
    index = os.environ.get("PIP_INDEX_URL", "https://pypi.org/simple").rstrip("/")
    try:
        with urllib.request.urlopen(f"{index}/evo/", timeout=15) as response:
            return response.status == 200, index
    except (urllib.error.URLError, OSError, ValueError) as e:
        return False, f"{index} ({e})"


def wheelhouse():
    """A local folder pip is told to look in (PIP_FIND_LINKS) that holds an evo distribution, or None."""
    for folder in os.environ.get("PIP_FIND_LINKS", "").split():
        if os.path.isdir(folder) and any(n.lower().startswith("evo-") for n in os.listdir(folder)):
            return folder
    return None


def run(command, env=None, what=None):
    result = subprocess.run(command, capture_output=True, text=True, env=env)
    if result.returncode != 0:
        print(f"FAIL {what or command[0]}: {' '.join(command)} exited {result.returncode}\n"
              f"{result.stdout[-3000:]}\n{result.stderr[-3000:]}")
        sys.exit(1)
    return result.stdout


def install_evo(folder, offline_from=None):
    """evo in a virtual environment at `folder` (kept between runs); from the registry, or with
    offline_from only from that wheel folder (False when that fails)."""
    python = os.path.join(folder, "bin", "python")
    if os.path.exists(os.path.join(folder, "bin", "evo_ape")):
        return True
    print(f"installing {EVO_REQUIREMENT} into {folder}")
    try:
        venv.EnvBuilder(with_pip=True, clear=True).create(folder)
    except Exception as e:  # ensurepip missing: Debian's python3-venv is not installed
        print(f"FAIL cannot create a virtual environment in {folder}: {e} (tools/setup.sh installs python3-venv)")
        sys.exit(1)
    command = [python, "-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--timeout", "60"]
    if offline_from:
        result = subprocess.run(command + ["--no-index", "--find-links", offline_from, EVO_REQUIREMENT],
                                capture_output=True, text=True)
        if result.returncode != 0:
            print(f"pip could not install {EVO_REQUIREMENT} from {offline_from} alone:\n{result.stderr[-2000:]}")
        return result.returncode == 0
    run(command + [EVO_REQUIREMENT], what="pip install evo")
    return True


def evo_stats(zip_path):
    """(statistics, number of errors) of an evo --save_results archive."""
    import numpy as np
    with zipfile.ZipFile(zip_path) as z:
        names = z.namelist()
        stats_name = next(n for n in names if n.endswith("stats.json"))
        stats = json.loads(z.read(stats_name))
        arrays = [n for n in names if os.path.basename(n).startswith("error_array.np")]  # evo names it .npz
        count = len(np.load(io.BytesIO(z.read(arrays[0])))) if arrays else None
    return stats, count


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("doe")
    parser.add_argument("--scenes", required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--frames", type=int, default=150)
    args = parser.parse_args()

    ok, where = registry_reachable()
    offline = None if ok else wheelhouse()
    if not ok and not offline:
        print(f"no package registry reachable at {where}: skipping the evo interop test")
        return 77
    try:
        import numpy  # noqa: F401
    except ImportError:
        print("FAIL numpy is not installed for", sys.executable, "- run tools/setup.sh")
        return 1

    os.makedirs(args.work, exist_ok=True)
    folder = os.path.join(args.work, "evo-venv")
    if not install_evo(folder, offline):
        print(f"no package registry reachable at {where}, and {offline} cannot provide evo alone: "
              "skipping the evo interop test")
        return 77
    bin_dir = os.path.join(folder, "bin")
    env = dict(os.environ, MPLBACKEND="Agg", HOME=os.path.join(args.work, "home"))
    os.makedirs(env["HOME"], exist_ok=True)
    print(run([os.path.join(bin_dir, "python"), "-c", "import evo; print('evo', evo.__version__)"], env).strip())

    dataset = os.path.join(args.work, "walking_xyz")
    track = os.path.join(args.work, "walking_xyz.track")
    run([args.doe, "render", os.path.join(args.scenes, "walking_xyz.yaml"), "-o", dataset, "--frames",
         str(args.frames), "--size", "320x240", "--force", "-q"], what="doe render")
    run([args.doe, "track", dataset, "--variant", "doe", "-o", track, "--force", "-q"], what="doe track")
    gt, est = os.path.join(dataset, "groundtruth.txt"), os.path.join(track, "trajectory.txt")

    ours_evo = json.loads(run([args.doe, "eval", gt, est, "--json", "--convention", "evo"], what="doe eval"))
    ours_tum = json.loads(run([args.doe, "eval", gt, est, "--json", "--delta", "1", "--delta-unit", "f"],
                              what="doe eval"))
    results = {}
    for name, extra in (("ape", ["-a"]), ("rpe_trans", ["--delta", "1", "--delta_unit", "f"]),
                        ("rpe_rot", ["--delta", "1", "--delta_unit", "f", "-r", "angle_deg"])):
        tool = "evo_ape" if name == "ape" else "evo_rpe"
        path = os.path.join(args.work, name + ".zip")
        if os.path.exists(path):
            os.remove(path)
        run([os.path.join(bin_dir, tool), "tum", gt, est, *extra, "--save_results", path, "--no_warnings"], env,
            what=tool)
        results[name] = evo_stats(path)

    failures, worst = [], 0.0

    def check(label, ours, theirs):
        nonlocal worst
        difference = abs(ours - theirs)
        worst = max(worst, difference)
        status = "ok" if difference <= TOLERANCE else "FAIL"
        print(f"{status:4s} {label:28s} doe {ours:.9f}  evo {theirs:.9f}  difference {difference:.2g}")
        if difference > TOLERANCE:
            failures.append(label)

    for key in STATISTICS:
        check(f"ATE {key} (evo convention)", ours_evo["ate"][key], results["ape"][0][key])
        check(f"ATE {key} (TUM convention)", ours_tum["ate"][key], results["ape"][0][key])
        check(f"RPE trans {key}", ours_evo["rpe"]["trans_" + key], results["rpe_trans"][0][key])
        check(f"RPE rot {key} (deg)", ours_evo["rpe"][f"rot_{key}_deg"], results["rpe_rot"][0][key])
    for label, ours, theirs in (("ATE pairs", ours_evo["pairs"], results["ape"][1]),
                                ("RPE pairs", ours_evo["rpe"]["pairs"], results["rpe_trans"][1])):
        if theirs is not None:
            print(f"{'ok' if ours == theirs else 'FAIL':4s} {label:28s} doe {ours}  evo {theirs}")
            if ours != theirs:
                failures.append(label)
    print(f"largest difference {worst:.3g} (tolerance {TOLERANCE:g}); TUM-convention RPE pairs "
          f"{ours_tum['rpe']['pairs']} against evo's {ours_evo['rpe']['pairs']}")
    for f in failures:
        print("FAIL", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
