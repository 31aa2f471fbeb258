"""Running a compiled Baxter scene in MuJoCo: stepping, trajectory tracking, grippers, contacts.

Divergence is detected in one place (:func:`raise_if_diverged`): MuJoCo resets a state that
became NaN / inf / huge and only counts a warning, which would otherwise go unnoticed. It is
checked every :data:`CHECK_STEPS` steps (and after the last): MuJoCo's warning counters keep
every divergence in between, and with checks after every 2 ms step the Python around a step
cost 0.2-0.26 ms, a third of a resting cloth's step (0.07-0.08 ms now).

Joint vectors use Pinocchio's whole-robot joint order (``BaxterModel.full_joint_names``) or
carry their names; MuJoCo's own joint order is hidden.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from robots.baxter_joints import ARMS, FINGER_OPEN, finger_positions
from robots.checks import ArgumentValueError
from robots.contacts import Contact, read_contacts
from robots.mujoco_baxter import gripper_actuator_name, joint_qpos_indices

#: Joint types with more than one coordinate, which :meth:`Simulation.copy_robot_state` skips.
_MULTI_DOF_JOINTS = (int(mujoco.mjtJoint.mjJNT_FREE), int(mujoco.mjtJoint.mjJNT_BALL))
#: Joint speed (rad/s or m/s) above which the simulation is declared unstable.
MAX_JOINT_SPEED = 50.0
#: Steps between divergence and speed checks (10 ms of simulated time at 2 ms steps).
CHECK_STEPS = 5
#: MuJoCo warnings that mean the state diverged (MuJoCo then resets it itself).
DIVERGENCE_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQACC,
)


class SimulationError(RuntimeError):
    """The simulation diverged (NaN / inf state, runaway speeds or MuJoCo instability)."""


def divergence_counts(data: mujoco.MjData) -> list[int]:
    """How often each of :data:`DIVERGENCE_WARNINGS` has been raised so far in ``data``."""
    return [data.warning[warning].number for warning in DIVERGENCE_WARNINGS]


def raise_if_diverged(data: mujoco.MjData, counts_before: list[int], time: float) -> None:
    """Raise :class:`SimulationError` if a divergence warning was raised since ``counts_before``
    (from :func:`divergence_counts`) or the state is not finite; ``time`` (s) is reported."""
    # MuJoCo resets the state itself when it meets NaN / inf / huge values and counts a
    # warning: report that instead of silently continuing from the reset state
    for warning, before in zip(DIVERGENCE_WARNINGS, counts_before, strict=True):
        if data.warning[warning].number > before:
            raise SimulationError(
                f"simulation state became non-finite or huge ({warning.name}) at t={time:.4f} s"
            )
    if not (np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))):
        raise SimulationError(f"simulation state became non-finite at t={data.time:.4f} s")


def step_checked(model: mujoco.MjModel, data: mujoco.MjData, n: int = 1) -> None:
    """Advance a bare model and data ``n`` time steps, raising :class:`SimulationError` within
    :data:`CHECK_STEPS` steps of the state diverging (see :func:`raise_if_diverged`)."""
    done = 0
    while done < n:
        chunk = min(CHECK_STEPS, n - done)
        counts = divergence_counts(data)
        time = float(data.time)
        mujoco.mj_step(model, data, nstep=chunk)
        raise_if_diverged(data, counts, time)
        done += chunk


@dataclass(frozen=True)
class TrackingResult:
    """How well a joint trajectory was followed.

    Attributes
    ----------
    times : np.ndarray, shape (K,)
        Simulation times of the samples, seconds from the start of the trajectory.
    reference, actual : np.ndarray, shape (K, n)
        Commanded (interpolated) and reached joint positions.
    joint_names : list of str
    """

    times: np.ndarray
    reference: np.ndarray
    actual: np.ndarray
    joint_names: list[str]

    @property
    def max_error(self) -> float:
        """Largest absolute joint error over the run (rad)."""
        return float(np.max(np.abs(self.actual - self.reference)))


class Simulation:
    """A compiled MuJoCo Baxter scene and its state.

    Parameters
    ----------
    model : mujoco.MjModel
        Compiled from :func:`robots.mujoco_baxter.baxter_spec` or
        :func:`robots.scene.workcell_spec` (possibly extended).
    joint_names : sequence of str
        The robot joints that ``set_joint_positions`` / ``joint_positions`` use, in order
        (normally ``BaxterModel.full_joint_names``).
    """

    def __init__(self, model: mujoco.MjModel, joint_names: Sequence[str]) -> None:
        self.model = model
        self.data = mujoco.MjData(model)
        self.joint_names = list(joint_names)
        self._qpos = joint_qpos_indices(model, self.joint_names)
        joint_ids = [
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name) for name in self.joint_names
        ]
        self._dof = np.array([model.jnt_dofadr[j] for j in joint_ids])
        # actuator driving each named joint (-1: none, e.g. the mimicking finger)
        self._actuator = np.full(len(self.joint_names), -1)
        for actuator in range(model.nu):
            joint = model.actuator_trnid[actuator, 0]
            if joint in joint_ids:
                self._actuator[joint_ids.index(joint)] = actuator
        kp = model.actuator_gainprm[:, 0]
        kv = -model.actuator_biasprm[:, 2]
        damping = model.dof_damping[model.jnt_dofadr[model.actuator_trnid[:, 0]]]
        # velocity feed-forward: the control offset that cancels the damping lag of a
        # position actuator moving at the reference speed
        self._feedforward = (kv + damping) / kp
        mujoco.mj_forward(model, self.data)

    @property
    def time(self) -> float:
        """Simulation time, seconds."""
        return float(self.data.time)

    def _check_vector(self, q: np.ndarray | Sequence[float]) -> np.ndarray:
        vector = np.asarray(q, dtype=float)
        if vector.shape != (len(self.joint_names),):
            raise ArgumentValueError(
                f"joint vector must have shape ({len(self.joint_names)},), got {vector.shape}"
            )
        if not np.all(np.isfinite(vector)):
            raise ArgumentValueError("joint vector contains non-finite values")
        return vector

    def set_joint_positions(self, q: np.ndarray | Sequence[float]) -> None:
        """Teleport the robot to ``q`` at rest and hold it there (actuator targets = ``q``)."""
        vector = self._check_vector(q)
        self.data.qpos[self._qpos] = vector
        self.data.qvel[:] = 0.0
        driven = self._actuator >= 0
        self.data.ctrl[self._actuator[driven]] = vector[driven]
        mujoco.mj_forward(self.model, self.data)

    def joint_positions(self) -> np.ndarray:
        """Current positions of ``joint_names`` (rad, m)."""
        return self.data.qpos[self._qpos].copy()

    def joint_velocities(self) -> np.ndarray:
        """Current velocities of ``joint_names`` (rad/s, m/s)."""
        return self.data.qvel[self._dof].copy()

    def site_pose(self, site: str) -> np.ndarray:
        """World pose (4, 4) of a site, e.g. ``grasp_site_name("left")``."""
        site_id = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, site)
        if site_id < 0:
            raise ArgumentValueError(f"the MuJoCo model has no site named {site!r}")
        pose = np.eye(4)
        pose[:3, :3] = self.data.site_xmat[site_id].reshape(3, 3)
        pose[:3, 3] = self.data.site_xpos[site_id]
        return pose

    def set_gripper(self, arm: str, opening: float) -> None:
        """Command a gripper: 0 closed, 1 fully open (takes effect as the simulation steps)."""
        if arm not in ARMS:
            raise ArgumentValueError(f"unknown arm {arm!r}; expected one of {ARMS}")
        left_finger, _ = finger_positions(opening)
        actuator = mujoco.mj_name2id(
            self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, gripper_actuator_name(arm)
        )
        self.data.ctrl[actuator] = left_finger

    def gripper_opening(self, arm: str) -> float:
        """Measured opening of a gripper, 0 (closed) to 1 (open)."""
        name = f"{'l' if arm == 'left' else 'r'}_gripper_l_finger_joint"
        index = joint_qpos_indices(self.model, [name])[0]
        return float(self.data.qpos[index] / FINGER_OPEN)

    def step(self, n: int = 1) -> None:
        """Advance ``n`` time steps; raise :class:`SimulationError` if the state diverges
        (checked every :data:`CHECK_STEPS` steps and after the last)."""
        if n < 0:
            raise ArgumentValueError(f"number of steps must be >= 0, got {n}")
        done = 0
        while done < n:
            chunk = min(CHECK_STEPS, n - done)
            counts = divergence_counts(self.data)
            time = self.time
            mujoco.mj_step(self.model, self.data, nstep=chunk)
            self._check(counts, time)
            done += chunk

    def _check(self, counts: list[int], time: float) -> None:
        """Raise :class:`SimulationError` if the state diverged since ``counts`` were read at
        ``time`` (s) or a robot joint runs away."""
        raise_if_diverged(self.data, counts, time)
        speed = np.max(np.abs(self.data.qvel[self._dof]))
        if speed > MAX_JOINT_SPEED:
            raise SimulationError(
                f"robot joint speed {speed:.1f} exceeds {MAX_JOINT_SPEED} at "
                f"t={self.data.time:.4f} s"
            )

    def hold(self, duration: float) -> None:
        """Step for ``duration`` seconds with the current actuator targets."""
        self.step(int(round(duration / self.model.opt.timestep)))

    def track(
        self,
        times: np.ndarray | Sequence[float],
        positions: np.ndarray | Sequence[Sequence[float]],
        joint_names: Sequence[str],
    ) -> TrackingResult:
        """Follow a time-indexed joint trajectory, linearly interpolated between samples.

        Parameters
        ----------
        times : array_like, shape (K,)
            Strictly increasing, seconds from now; ``times[0]`` must be 0.
        positions : array_like, shape (K, n)
            Joint targets at ``times`` for ``joint_names`` (a subset of ``self.joint_names``).
        joint_names : sequence of str

        Returns
        -------
        TrackingResult
            One sample per simulation step.
        """
        t = np.asarray(times, dtype=float)
        q = np.asarray(positions, dtype=float)
        names = list(joint_names)
        unknown = [name for name in names if name not in self.joint_names]
        if unknown:
            raise ArgumentValueError(
                f"trajectory names joints the simulation does not drive: {unknown}"
            )
        if t.ndim != 1 or len(t) < 2 or t[0] != 0.0 or np.any(np.diff(t) <= 0):
            raise ArgumentValueError("times must be a strictly increasing vector starting at 0")
        if q.shape != (len(t), len(names)) or not np.all(np.isfinite(q)):
            raise ArgumentValueError(f"positions must be finite with shape {(len(t), len(names))}")
        columns = np.array([self.joint_names.index(name) for name in names])
        actuators = self._actuator[columns]
        if np.any(actuators < 0):
            raise ArgumentValueError("trajectory includes a joint without an actuator")
        slopes = np.diff(q, axis=0) / np.diff(t)[:, None]
        dt = self.model.opt.timestep
        steps = int(np.floor(t[-1] / dt + 1e-9))
        # the targets of every step at once: the reference at the end of each step, with the
        # velocity feed-forward of its segment (none once the trajectory has ended)
        now = np.arange(1, steps + 1) * dt
        segment = np.minimum(np.searchsorted(t, now, side="right") - 1, len(t) - 2)
        reference = q[segment] + slopes[segment] * (now - t[segment])[:, None]
        velocity = np.where((now < t[-1])[:, None], slopes[segment], 0.0)
        controls = reference + velocity * self._feedforward[actuators]
        sample_times = np.empty(steps)
        actual = np.empty((steps, len(names)))
        qpos = self._qpos[columns]
        model, data = self.model, self.data
        start = self.time
        counts, checked = divergence_counts(data), start
        for k in range(steps):
            data.ctrl[actuators] = controls[k]
            mujoco.mj_step(model, data)
            sample_times[k] = data.time - start
            actual[k] = data.qpos[qpos]
            if (k + 1) % CHECK_STEPS == 0 or k == steps - 1:
                self._check(counts, checked)
                counts, checked = divergence_counts(data), float(data.time)
        data.ctrl[actuators] = q[-1]
        return TrackingResult(sample_times, reference, actual, names)

    def contacts(self) -> list[Contact]:
        """The active contacts, with their normal forces (see :mod:`robots.contacts`)."""
        return read_contacts(self.model, self.data)

    def copy_robot_state(self, source: Simulation) -> None:
        """Take the robot's state from another scene with the same robot (no time passes).

        Every joint and actuator that both scenes have by name (the robot's: the arms, head
        and fingers) gets ``source``'s position, velocity and control here; the rest of this
        scene (e.g. a garment) is left as it is.

        Raises
        ------
        ArgumentValueError
            One of this scene's :attr:`joint_names` is missing from ``source``.
        """
        model, data = self.model, self.data
        missing = [name for name in self.joint_names if name not in source.joint_names]
        if missing:
            raise ArgumentValueError(f"the source scene lacks the joints {missing}")
        for joint in range(source.model.njnt):
            name = mujoco.mj_id2name(source.model, mujoco.mjtObj.mjOBJ_JOINT, joint)
            here = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name) if name else -1
            if here < 0 or model.jnt_type[here] != source.model.jnt_type[joint]:
                continue
            if int(model.jnt_type[here]) in _MULTI_DOF_JOINTS:
                continue  # the robot has hinges and slides only
            data.qpos[model.jnt_qposadr[here]] = source.data.qpos[source.model.jnt_qposadr[joint]]
            data.qvel[model.jnt_dofadr[here]] = source.data.qvel[source.model.jnt_dofadr[joint]]
        for actuator in range(source.model.nu):
            name = mujoco.mj_id2name(source.model, mujoco.mjtObj.mjOBJ_ACTUATOR, actuator)
            here = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name) if name else -1
            if here >= 0:
                data.ctrl[here] = source.data.ctrl[actuator]
        mujoco.mj_forward(model, data)
