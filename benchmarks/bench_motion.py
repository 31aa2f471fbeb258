"""Baxter motion planning: this project's OMPL planner against pyroboplan's RRT-Connect.

Both plan the same problems (the stored suite and seeded random table scenes) on the same
Baxter arm model: same URDF, same locked joints, same collision pairs and obstacles, the same
edge-checking resolution. pyroboplan pins another Pinocchio, so it runs in a virtual
environment of its own (created on first use with ``pip install pyroboplan``) driven as a
subprocess. Ours is timed plan + shortcut + time parameterisation; pyroboplan's is planning
only (its paths are not shortened), so the ratios favour the peer.

Usage: ``python benchmarks/bench_motion.py [--quick] [--peer-venv DIR]``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import venv
from pathlib import Path

import numpy as np

from planners.motion.collision import DEFAULT_RESOLUTION
from planners.problems.generate import random_problems
from planners.problems.library import load_problem_set
from planners.testing.benchmark import format_summary, run_benchmark, summarise
from robots.assets import baxter_assets

ROOT = Path(__file__).resolve().parent.parent
# Run by the pyroboplan environment's Python, never imported here.
PEER_SCRIPT = Path(__file__).resolve().parent / "pyroboplan_peer.py"


def peer_python(venv_dir: Path) -> Path:
    """Python of the pyroboplan environment, created and filled on first use."""
    python = venv_dir / "bin" / "python"
    if not python.exists():
        print(f"creating {venv_dir} with pyroboplan (one-off, a few minutes)", flush=True)
        venv.create(venv_dir, with_pip=True)
        subprocess.run([str(python), "-m", "pip", "install", "-q", "pyroboplan"], check=True)
    return python


def peer_job(problems, *, runs: int, timeout_s: float, max_connection_dist: float) -> dict:
    """The JSON job of ``benchmarks/pyroboplan_peer.py`` for these problems."""
    assets = baxter_assets()
    entries = []
    for problem in problems:
        robot = problem.build_robot()
        objects = robot.collision_model.geometryObjects
        entries.append(
            {
                "name": problem.name,
                "reference_q": robot.reference_q.tolist(),
                "free_joints": robot.joint_names,
                "pairs": [
                    [objects[p.first].name, objects[p.second].name]
                    for p in robot.collision_model.collisionPairs
                ],
                "obstacles": [o.to_dict() for o in problem.obstacles],
                "start": problem.start.tolist(),
                "goal": problem.goal.tolist(),
            }
        )
    return {
        "urdf": str(assets.urdf),
        "package_dir": str(assets.package_dir),
        "resolution": DEFAULT_RESOLUTION,
        "runs": runs,
        "timeout_s": timeout_s,
        "max_connection_dist": max_connection_dist,
        "problems": entries,
    }


def run_peer(python: Path, job: dict) -> list[dict]:
    """Run the peer script in its environment; one record per (problem, run)."""
    result = subprocess.run(
        [str(python), str(PEER_SCRIPT)],
        input=json.dumps(job),
        capture_output=True,
        text=True,
        check=True,
    )
    return [json.loads(line) for line in result.stdout.splitlines() if line.startswith("{")]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer problems and runs")
    parser.add_argument("--peer-venv", type=Path, default=ROOT / ".venv-pyroboplan")
    parser.add_argument("--timeout", type=float, default=1.0, help="per query, seconds")
    args = parser.parse_args(argv)
    suite = load_problem_set("all")
    randoms = random_problems(5 if args.quick else 20, rng=2024)
    if args.quick:
        suite = suite[::4]
    runs = 1 if args.quick else 3
    python = peer_python(args.peer_venv)
    print(f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    for label, problems in (("suite", suite), ("random", randoms)):
        ours = run_benchmark(["RRTConnect"], problems, runs=runs, timeout_s=args.timeout)
        summary = summarise(ours)[0]
        print(f"\n== {label}: {len(problems)} problems x {runs} runs ==")
        print(format_summary([summary]))
        solved = [r["total_time_s"] for r in ours if r["success"]]
        ours_median = float(np.median(solved))
        worst = max(solved)
        failed = sum(not r["success"] for r in ours)
        print(
            f"ours: worst total {worst * 1e3:.1f} ms, {failed} unsolved within {args.timeout} s, "
            f"median total {ours_median * 1e3:.2f} ms"
        )
        peer_medians = []
        for connection in (float("inf"), 2.5):
            job = peer_job(
                problems, runs=runs, timeout_s=args.timeout, max_connection_dist=connection
            )
            peer = run_peer(python, job)
            peer_solved = [r["time_s"] for r in peer if r["success"]]
            peer_rate = len(peer_solved) / len(peer)
            peer_median = float(np.median(peer_solved)) if peer_solved else float("nan")
            ratio = peer_median / ours_median
            peer_medians.append(peer_median)
            print(
                f"pyroboplan RRT-Connect (max_connection_dist={connection}): success "
                f"{peer_rate:.1%}, median plan {peer_median * 1e3:.2f} ms -> ours (total) is "
                f"{ratio:.1f}x faster; success ours {summary['success_rate']:.1%}"
            )
        fastest_ratio = min(peer_medians) / ours_median
        print(
            f"targets ({label}): all solved within {args.timeout} s: {failed == 0} (worst "
            f"{worst * 1e3:.1f} ms); median total <= 10 ms: {ours_median <= 0.010}; >= 10x "
            f"pyroboplan's fastest setting: {fastest_ratio >= 10.0} ({fastest_ratio:.1f}x)"
        )
        print(f"load average now: {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
