"""Peer planner for ``benchmarks/bench_motion.py``: pyroboplan's RRT-Connect on the same problems.

Runs as a script inside its own virtual environment (pyroboplan pins another Pinocchio), so it
imports only numpy, pinocchio, coal and pyroboplan. It reads a JSON job on stdin: the URDF and
package folder, the check resolution, and per problem the whole-robot reference configuration,
the free joints, the collision pairs by geometry name, the obstacles, start and goal. It
prints one JSON object per (problem, run): ``{"problem", "run", "success", "time_s"}``.
"""

import json
import sys
import time

import coal
import numpy as np
import pinocchio as pin
from pyroboplan.planning.rrt import RRTPlanner, RRTPlannerOptions


def _obstacle_geometry(obstacle):
    size = obstacle["size"]
    if obstacle["shape"] == "box":
        return coal.Box(*size)
    if obstacle["shape"] == "sphere":
        return coal.Sphere(size[0])
    return coal.Cylinder(size[0], size[1])


def _build(job, problem):
    model = pin.buildModelFromUrdf(job["urdf"])
    geometry = pin.buildGeomFromUrdf(
        model, job["urdf"], pin.COLLISION, package_dirs=[job["package_dir"]]
    )
    free = set(problem["free_joints"])
    locked = [model.getJointId(n) for n in model.names[1:] if n not in free]
    reference = np.array(problem["reference_q"])
    model, [geometry] = pin.buildReducedModel(model, [geometry], locked, reference)
    for obstacle in problem["obstacles"]:
        placement = pin.SE3(pin.rpy.rpyToMatrix(*obstacle["rpy"]), np.array(obstacle["position"]))
        geometry.addGeometryObject(
            pin.GeometryObject(obstacle["name"], 0, 0, placement, _obstacle_geometry(obstacle))
        )
    geometry.removeAllCollisionPairs()
    for first, second in problem["pairs"]:
        geometry.addCollisionPair(
            pin.CollisionPair(geometry.getGeometryId(first), geometry.getGeometryId(second))
        )
    return model, geometry


def main():
    job = json.load(sys.stdin)
    for problem in job["problems"]:
        model, geometry = _build(job, problem)
        for run in range(job["runs"]):
            options = RRTPlannerOptions(
                max_step_size=job["resolution"],
                max_connection_dist=job["max_connection_dist"],
                rrt_connect=True,
                bidirectional_rrt=True,
                max_planning_time=job["timeout_s"],
                rng_seed=run + 1,
                fast_return=True,
            )
            planner = RRTPlanner(model, geometry, options)
            began = time.perf_counter()
            path = planner.plan(np.array(problem["start"]), np.array(problem["goal"]))
            elapsed = time.perf_counter() - began
            record = {
                "problem": problem["name"],
                "run": run,
                "success": path is not None,
                "time_s": elapsed,
            }
            print(json.dumps(record), flush=True)


if __name__ == "__main__":
    main()
