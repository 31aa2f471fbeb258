"""The cloth's material and the scene's solver settings: :class:`Fabric` (mesh and material of
one garment) and :class:`ClothSolver` (time step, solver and its iterations for the whole
scene), both applied by :func:`robots.cloth_model.add_garment`."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco

from robots.checks import (
    ArgumentTypeError,
    ArgumentValueError,
    check_flag,
    check_integer,
    check_number,
    check_vector,
)

__all__ = ["SOLVER_METHODS", "ClothSolver", "Fabric"]

#: :attr:`ClothSolver.method` -> MuJoCo solver.
SOLVER_METHODS = {"cg": mujoco.mjtSolver.mjSOL_CG, "newton": mujoco.mjtSolver.mjSOL_NEWTON}


@dataclass(frozen=True)
class Fabric:
    """Material and mesh of a simulated garment.

    Attributes
    ----------
    mass_per_area : float
        kg/m^2 (cotton jersey: 0.15-0.2).
    young : float
        Young's modulus of the elastic shell, Pa.
    poisson : float
        Poisson's ratio, in [0, 0.5).
    thickness : float
        Elastic shell thickness, m (stretch stiffness ~ ``young * thickness``, bending
        ~ ``young * thickness**3``).
    damping : float
        Rayleigh damping of the elasticity, s.
    friction : float
        Sliding friction coefficient against everything the cloth touches.
    edge_length : float
        Target triangle side of the mesh, m.
    radius : float
        Collision half-thickness of the cloth, m.
    self_collision : bool
        Whether the cloth collides with itself.
    rgba : tuple of float
        Colour.
    """

    mass_per_area: float = 0.2
    young: float = 3.0e6
    poisson: float = 0.3
    thickness: float = 0.2e-3
    damping: float = 0.002
    friction: float = 0.8
    edge_length: float = 0.05
    radius: float = 0.003
    self_collision: bool = True
    rgba: tuple[float, float, float, float] = (0.85, 0.25, 0.2, 1.0)

    def __post_init__(self) -> None:
        positive = {
            "mass_per_area": self.mass_per_area,
            "young": self.young,
            "thickness": self.thickness,
            "edge_length": self.edge_length,
            "radius": self.radius,
        }
        for name, value in positive.items():
            check_number(value, f"fabric {name}", minimum=0.0, low_open=True)
        check_number(self.poisson, "fabric poisson", minimum=0.0, maximum=0.5, high_open=True)
        check_number(self.damping, "fabric damping", minimum=0.0)
        check_number(self.friction, "fabric friction", minimum=0.0)
        check_flag(self.self_collision, "fabric self_collision")
        rgba = check_vector(self.rgba, "fabric rgba", length=4)
        if not all(0.0 <= c <= 1.0 for c in rgba):
            raise ArgumentValueError(f"fabric rgba must be 4 values in [0, 1], got {self.rgba}")


@dataclass(frozen=True)
class ClothSolver:
    """MuJoCo solver settings :func:`add_garment` gives the whole scene (they are global).

    The defaults are the settings used before this class existed, and those of piles and
    carts; every faster setting below changes placements (the cloth is chaotic), so each is
    an option here. The fold and flatten workcell picks its own
    (``graphcloth.pipeline.scene.FOLD_SOLVER``; README "Speed", ``benchmarks/bench_sim.py``).

    Attributes
    ----------
    tolerance : float
        Constraint solver tolerance (MuJoCo ``opt.tolerance``, > 0). 1e-6 steps a carry
        ~1.2x faster (the solver is ~60% of a carry step).
    iterations : int
        Most constraint solver iterations per step (>= 1).
    sleep : bool
        Let the resting cloth sleep (MuJoCo's sleeping islands): while Baxter moves to a grasp
        or back home, a garment at rest costs only the robot's step. A grasp wakes it (an
        active equality to the awake gripper); :meth:`robots.cloth_runtime.Cloth.pin_vertex`
        wakes it explicitly (the world anchor does not). On the one short sleeve top checked
        (seed 0) the last fold step then missed by 20 cm (0.7 cm without), though the cloth
        was never asleep while held (0 of 12,897 held steps): not a missed wake-up. It saves
        little in a fold: the cloth rests below the tolerance in only 18% of the steps, and a
        sleeping cloth's step still costs a third of an awake one (MuJoCo's discrete
        integrator assembles the flex's stretch stiffness every step, asleep or not).
    sleep_tolerance : float
        Speed below which a tree counts as resting, m/s (MuJoCo ``opt.sleep_tolerance``, > 0).
    timestep : float, optional
        Simulation time step, s (> 0); default: keep the scene's (Baxter's 2 ms). 4 ms steps a
        carry ~2x faster per simulated second.
    method : str
        Constraint solver: ``"cg"`` (MuJoCo's conjugate gradient, the default of piles and
        carts) or ``"newton"``. At 4 ms steps CG at tolerance 1e-6 left the folded cloth
        jittering, never at rest; Newton at 4 ms let it rest in most fold steps
        (``benchmarks/bench_sim.py``, README "Speed, fourth pass").
    """

    tolerance: float = 1e-8
    iterations: int = 100
    sleep: bool = False
    sleep_tolerance: float = 1e-3
    timestep: float | None = None
    method: str = "cg"

    def __post_init__(self) -> None:
        for name in ("tolerance", "sleep_tolerance"):
            check_number(getattr(self, name), f"solver {name}", minimum=0.0, low_open=True)
        check_integer(self.iterations, "solver iterations", minimum=1, maximum=100_000)
        check_flag(self.sleep, "solver sleep")
        if self.timestep is not None:
            check_number(self.timestep, "solver timestep", minimum=0.0, maximum=1.0, low_open=True)
        if not isinstance(self.method, str):
            raise ArgumentTypeError(f"solver method must be a str, got {self.method!r}")
        if self.method not in SOLVER_METHODS:
            raise ArgumentValueError(
                f"solver method must be one of {tuple(SOLVER_METHODS)}, got {self.method!r}"
            )

    def apply(self, spec: mujoco.MjSpec) -> None:
        """Set these options on ``spec`` (before ``compile``)."""
        if self.timestep is not None:
            spec.option.timestep = self.timestep
        spec.option.tolerance = self.tolerance
        spec.option.iterations = self.iterations
        spec.option.sleep_tolerance = self.sleep_tolerance
        spec.option.solver = SOLVER_METHODS[self.method]
        sleep = int(mujoco.mjtEnableBit.mjENBL_SLEEP)
        if self.sleep:
            spec.option.enableflags |= sleep
        else:
            spec.option.enableflags &= ~sleep
