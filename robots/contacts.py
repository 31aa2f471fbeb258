"""MuJoCo contacts, read one way: a reading (:class:`Contact`) and a log over time.

A contact side is named by its geom and that geom's body; a side that is cloth (a flex) is
named by the flex, and by the vertex body where MuJoCo reports the vertex. URDF collision
geoms have no names: they read ``"geom <index>"``.

:class:`ContactLog` gathers the robot-versus-scene contacts of an execution, one
:class:`SceneContact` per (robot geom, scene element) pair. Robot geoms are those with
:data:`robots.mujoco_baxter.ROBOT_CONTYPE`; they never collide with each other in MuJoCo
(self-collision is Pinocchio's job), so every robot contact has a scene side.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass

import mujoco
import numpy as np

from robots.mujoco_baxter import ROBOT_CONTYPE

__all__ = ["Contact", "ContactLog", "SceneContact", "read_contact", "read_contacts"]


@dataclass(frozen=True)
class Contact:
    """One MuJoCo contact: the two sides' geoms and bodies, point (world, m), normal force (N)."""

    geom1: str
    geom2: str
    body1: str
    body2: str
    position: np.ndarray
    normal_force: float


def _side(model: mujoco.MjModel, contact, k: int) -> tuple[str, str]:
    """(geom, body) names of one side of a contact."""
    geom = int(contact.geom[k])
    if geom >= 0:
        name = model.geom(geom).name or f"geom {geom}"
        return name, model.body(model.geom_bodyid[geom]).name
    flex = int(contact.flex[k])
    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_FLEX, flex) or f"flex {flex}"
    vertex = int(contact.vert[k])
    if vertex >= 0:
        return name, model.body(model.flex_vertbodyid[model.flex_vertadr[flex] + vertex]).name
    return name, name


def read_contact(
    model: mujoco.MjModel, data: mujoco.MjData, index: int, *, swap: bool = False
) -> Contact:
    """The active contact ``index`` of ``data`` (sides swapped if ``swap``), with its force."""
    contact = data.contact[index]
    force = np.zeros(6)
    mujoco.mj_contactForce(model, data, index, force)
    first, second = (1, 0) if swap else (0, 1)
    geom1, body1 = _side(model, contact, first)
    geom2, body2 = _side(model, contact, second)
    return Contact(geom1, geom2, body1, body2, contact.pos.copy(), float(force[0]))


def read_contacts(model: mujoco.MjModel, data: mujoco.MjData) -> list[Contact]:
    """Every active contact of ``data``, with its normal force."""
    return [read_contact(model, data, index) for index in range(data.ncon)]


@dataclass(frozen=True)
class SceneContact:
    """Contacts between one robot geom and one scene element, over an execution.

    Attributes
    ----------
    robot_geom, robot_body : str
        The robot's side.
    scene_geom, scene_body : str
        The scene's side (a geom and its body; for cloth, the flex and a vertex body).
    first_time, last_time : float
        Seconds from the start of the execution at which the contact was first / last seen.
    samples : int
        Number of contact readings that saw it.
    max_normal_force : float
        Largest normal force seen, N.
    position : np.ndarray, shape (3,)
        World point of the first reading, metres.
    """

    robot_geom: str
    robot_body: str
    scene_geom: str
    scene_body: str
    first_time: float
    last_time: float
    samples: int
    max_normal_force: float
    position: np.ndarray

    def describe(self) -> str:
        """One line: which robot part touched what, when and how hard."""
        return (
            f"{self.robot_body}/{self.robot_geom} touches {self.scene_body}/{self.scene_geom} "
            f"at t = {self.first_time:.3f}-{self.last_time:.3f} s "
            f"(max {self.max_normal_force:.1f} N)"
        )


@dataclass(frozen=True)
class SplitContacts:
    """The contacts of a :class:`ContactLog`, each group in order of first appearance."""

    unexpected: tuple[SceneContact, ...]
    allowed: tuple[SceneContact, ...]


class ContactLog:
    """Robot-versus-scene contacts gathered over an execution, one entry per element pair.

    Parameters
    ----------
    model : mujoco.MjModel
    allowed : collection of str
        Scene geoms, bodies or flexes the robot is expected to touch (e.g. cloth).
    """

    def __init__(self, model: mujoco.MjModel, allowed: Collection[str] = ()) -> None:
        self.model = model
        self.allowed = set(allowed)
        self._robot_geoms = model.geom_contype == ROBOT_CONTYPE
        self._entries: dict[tuple[str, str], SceneContact] = {}
        self._allowed_pairs: set[tuple[str, str]] = set()

    def read(self, data: mujoco.MjData, time: float) -> None:
        """Add the penetrating robot-versus-scene contacts of ``data``, seen at ``time`` (s)."""
        # A scene with cloth has hundreds of cloth-versus-table contacts: keep only the
        # penetrating robot-versus-scene ones with array operations before looking at each.
        geoms = data.contact.geom[: data.ncon]
        robot_side = (geoms >= 0) & self._robot_geoms[np.maximum(geoms, 0)]
        touching = data.contact.dist[: data.ncon] <= 0.0
        for index in np.flatnonzero(touching & (robot_side[:, 0] != robot_side[:, 1])):
            # the robot's side first
            reading = read_contact(self.model, data, int(index), swap=not robot_side[index, 0])
            key = (reading.geom1, reading.geom2)
            if self.allowed & {reading.geom2, reading.body2}:
                self._allowed_pairs.add(key)
            previous = self._entries.get(key)
            force = reading.normal_force
            if previous is None:
                self._entries[key] = SceneContact(
                    reading.geom1,
                    reading.body1,
                    reading.geom2,
                    reading.body2,
                    time,
                    time,
                    1,
                    force,
                    reading.position,
                )
            else:
                self._entries[key] = SceneContact(
                    previous.robot_geom,
                    previous.robot_body,
                    previous.scene_geom,
                    previous.scene_body,
                    previous.first_time,
                    time,
                    previous.samples + 1,
                    max(previous.max_normal_force, force),
                    previous.position,
                )

    def split(self) -> SplitContacts:
        """Unexpected and allowed contacts, each in order of first appearance."""
        ordered = sorted(self._entries.items(), key=lambda item: item[1].first_time)
        return SplitContacts(
            unexpected=tuple(c for key, c in ordered if key not in self._allowed_pairs),
            allowed=tuple(c for key, c in ordered if key in self._allowed_pairs),
        )
