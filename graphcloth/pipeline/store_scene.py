"""The storage task's scene: a settled pile on the table between two baskets (one per arm,
:func:`graphcloth.pipeline.workcell.storage_workcell`), Baxter, its motion planners and
cameras, and which items the baskets hold."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from graphcloth.pipeline.scoring import covered_area
from graphcloth.pipeline.store_config import StoreConfig
from robots.rest import Rest, come_to_rest

#: How far outside a basket's walls a seen point still counts as the basket, m: the pixels
#: that see a wall's outer face back-project onto the face's plane (Felzenszwalb took that
#: strip for cloth, and a grasp there is empty), well under the 3 mm cloth radius by which
#: cloth lying on the face is seen off it.
WALL_FACE_TOLERANCE = 0.001
#: How far above a basket's rim a seen point must lie to be cloth on the rim, m: under the
#: 3 mm cloth radius, over the back-projection's error on the bare wall top.
RIM_CLEARANCE = 0.002
#: Cloth seen outside a basket's wall within this distance of its outer face, and higher than
#: :data:`HANGING_HEIGHT` over the table, hangs down that face from the rim, m: the camera over
#: the pile sees the faces of the baskets' inner walls (y = +-0.42 m) at a slant.
OVERHANG_BAND = 0.05
#: Cloth lying on the table is seen within its radius (3 mm) and its folds above the top; cloth
#: seen higher than this over the table beside a wall hangs from the wall's top, m.
HANGING_HEIGHT = 0.025
#: Pixels of hanging cloth that mark a wall as hung over (a wall's bare face shows none: it is
#: seen on the face's plane, and :data:`WALL_FACE_TOLERANCE` leaves it out).
OVERHANG_PIXELS = 4
#: Where a wall is hung over, the cloth inside the basket within this distance of the wall's
#: outer face is grasped again, m: the part of the item hanging over the wall lies along it.
OVERHANG_REACH = 0.15
#: With ``StoreConfig.rim_parts``, cloth the segmentation gives no area within this distance of
#: a basket's walls' outer faces is split into its connected parts, m: the grasp band inside a
#: wall (``basket_margin``, 5 cm, on) by 5 cm, where an item hanging over that wall lies, away
#: from the middle of the heap, where what is already stored lies.
RIM_PARTS_REACH = 0.10
#: An item has fallen off the table when most of its vertices lie this far or more below the
#: table top, m: no arm reaches it there (the floor lies 0.75 m lower), so the episode cannot
#: succeed any more; cloth draped over the table's edge stays above it.
FALLEN_DEPTH = 0.1
#: With ``StoreConfig.wall_view``, the basket view's camera height over the table top, m: the
#: overhead camera (60 degrees vertical, image up = world +x) moved over a basket's centre sees
#: 0.46 m either way along x and 0.62 m along y at the table, the whole basket, its walls'
#: tops and the table 0.3 m beyond its walls (the pile's camera sees |y| <= 0.64 m at the rim
#: only; the outer walls lie at |y| = 0.72 m); its rim lies 0.68 m away, over the camera's
#: 0.5 m near clipping distance with 18 cm for cloth heaped over it.
WALL_VIEW_HEIGHT = 0.8
#: In the basket view, the cloth inside the basket within this distance (xy, m) of cloth seen
#: over a wall's top or outside it is grasped: from ``basket_margin`` (5 cm) inside the
#: wall's outer face on by 4 cm, where the item hanging over it lies inside.
WALL_VIEW_REACH = 0.09
#: With ``StoreConfig.wall_repair``, cloth on the table within this distance of a basket's
#: footprint, seen from over the basket, is the part outside of an item hanging over its wall,
#: m: the held-out piles' items left over a wall lay 21-79 % inside, their centres within
#: 6 cm of the wall (a 0.3-0.37 m item hangs no farther out than that).
REPAIR_REACH = 0.2
#: With ``StoreConfig.wall_repair``, a grasp on the table beside a basket keeps this far from
#: its walls' outer faces, m: the open fingers reach 37 mm from the grasp point across (inside,
#: ``basket_margin`` counts the wall's 1 cm too); tuning pile 641's end had an item's part
#: outside lying 2-7 cm in front of the front wall.
OUTSIDE_MARGIN = 0.04


class StoreScene:
    """Baxter, the table, the basket and a settled pile of ``config.items`` (call ``close``).

    Attributes: ``config``, ``world`` (:class:`graphcloth.datasets.piles.PileWorld`),
    ``simulation``, ``pile``, ``workcell``, ``planners`` (built per arm on first use),
    ``home`` (the parked pose per arm), ``baskets`` (per arm, the box ``(low, high)`` an item
    must lie in to count as stored in that arm's basket, m), ``rim_z`` (the baskets' rim, m).
    """

    def __init__(self, config: StoreConfig) -> None:
        from graphcloth.datasets.piles import (
            REFERENCE_ITEMS,
            PileConfig,
            build_pile_world,
            settle_pile_world,
        )
        from graphcloth.pipeline.workcell import (
            STORAGE_BASKETS,
            STORAGE_PILE_CENTER,
            storage_workcell,
        )
        from robots.baxter import ARMS, PARKED_POSE
        from robots.pile_view import PileRenderer
        from robots.rendering import CameraRenderer

        self.config = config
        self.pile_config = PileConfig(
            items=REFERENCE_ITEMS[: config.items],
            image_size=config.image_size,
            edge_length=config.edge_length,
            center=STORAGE_PILE_CENTER,
            camera_center=STORAGE_PILE_CENTER,
            # a pile with an item narrower than two edges of the quick 8 cm mesh is built
            fit_narrow_items=True,
        )
        # the pile is drawn as for any view (its layout does not depend on the image)
        workcell = storage_workcell(config.image_size, camera_height=self.pile_config.camera_height)
        self.world = build_pile_world(self.pile_config, config.seed, 0, workcell=workcell)
        self.settled_s = settle_pile_world(self.world, self.pile_config)
        self.simulation = self.world.simulation
        self.pile = self.world.pile
        self.workcell = self.world.workcell
        basket = self.workcell.basket
        top = self.workcell.table.top_z
        self.baskets = {
            arm: dataclasses.replace(basket, center_xy=tuple(center)).interior(top)
            for arm, center in STORAGE_BASKETS.items()
        }
        self.rim_z = top + basket.size[2]
        self.home = {arm: np.array(PARKED_POSE[arm], dtype=float) for arm in ARMS}
        self.planners: dict[str, Any] = {}
        width, height = config.image_size
        self._overhead = PileRenderer(self.simulation.model, height, width)
        video_width, video_height = config.video_size
        self._video = CameraRenderer(self.simulation.model, video_height, video_width)
        self.initial_area = self._table_area(np.zeros(config.items, dtype=bool))

    @property
    def table_top_z(self) -> float:
        """Height of the table top, m."""
        return self.workcell.table.top_z

    def planner(self, arm: str):
        """The arm's :class:`~planners.motion.MotionPlanner` (table and basket as obstacles)."""
        if arm not in self.planners:
            from planners.motion import MotionPlanner
            from robots.baxter import load_baxter
            from robots.scene import workcell_obstacles

            robot = load_baxter(arm).add_obstacles(workcell_obstacles(self.workcell))
            self.planners[arm] = MotionPlanner(robot)
        return self.planners[arm]

    def arm_q(self, arm: str) -> np.ndarray:
        """Current configuration of one arm, radians (shape (7,))."""
        from robots.baxter import arm_joint_names

        names = list(self.simulation.joint_names)
        q = self.simulation.joint_positions()
        return np.array([q[names.index(n)] for n in arm_joint_names(arm)])

    def grasp_site(self, arm: str) -> np.ndarray:
        """World pose (4, 4) of one gripper's grasp frame."""
        from robots.mujoco_baxter import grasp_site_name

        return self.simulation.site_pose(grasp_site_name(arm))

    def basket_xy(self, arm: str) -> np.ndarray:
        """World (x, y) of the centre of the arm's basket, m."""
        low, high = self.baskets[arm]
        return (low[:2] + high[:2]) / 2.0

    def release_xy(self, arm: str) -> np.ndarray:
        """World (x, y) over the arm's basket where the gripper lets go, m: its centre moved by
        ``config.release_offset`` (along x; along y away from the pile, towards the outer wall)."""
        dx, outward = self.config.release_offset
        center = self.basket_xy(arm)
        side = np.sign(center[1] - self.pile_config.center[1])
        return center + np.array([dx, side * outward])

    def sweep_xy(self, arm: str) -> np.ndarray:
        """World (x, y) the grasp frame moves on its way down into the arm's basket, m:
        ``config.release_sweep`` (along x; along y away from the pile)."""
        dx, outward = self.config.release_sweep
        side = np.sign(self.basket_xy(arm)[1] - self.pile_config.center[1])
        return np.array([dx, side * outward])

    def basket_shares(self) -> np.ndarray:
        """Share of each item's vertices inside the basket that holds most of it, (K,)."""
        shares = [self.pile.share_inside(low, high) for low, high in self.baskets.values()]
        return np.max(shares, axis=0)

    def stored(self) -> np.ndarray:
        """Which items are inside a basket (either), (K,) bool."""
        return self.basket_shares() >= self.config.stored_share

    def fallen(self) -> np.ndarray:
        """Which items have fallen off the table (most vertices :data:`FALLEN_DEPTH` or more
        below its top), (K,) bool."""
        below = self.table_top_z - FALLEN_DEPTH
        return np.array([np.mean(v[:, 2] < below) > 0.5 for v in self.pile.vertices()])

    def _table_area(self, stored: np.ndarray) -> float:
        left = [v for v, done in zip(self.pile.vertices(), stored, strict=True) if not done]
        return covered_area(np.concatenate(left)) if left else 0.0

    def coverage(self) -> float:
        """Table area the items not yet stored cover / what the whole pile covered at first."""
        return self._table_area(self.stored()) / self.initial_area

    def come_to_rest(self) -> Rest:
        """Simulate the scene as it is (the arms still, no air drag, the working time step)
        until every cloth vertex moved less than ``config.rest_speed`` times
        ``config.rest_window_s`` over the last window, or ``config.rest_cap_s`` has passed
        (:func:`robots.rest.come_to_rest`): the settling after a drop or a release ends at
        5 cm/s, and the pile then went on sinking 5-20 mm before the next grasp closed.

        Returns
        -------
        robots.rest.Rest
            Also when the cap is hit (``at_rest`` False).
        """
        config = self.config
        return come_to_rest(
            self.simulation, self.pile.all_vertices, config.rest_cap_s,
            window_s=config.rest_window_s, rest_speed=config.rest_speed,
        )  # fmt: skip

    def view(self):
        """The overhead :class:`~robots.pile_view.PileView` (RGB, depth, ground-truth labels)."""
        from robots.scene import OVERHEAD_CAMERA

        return self._overhead.render(self.simulation.data, OVERHEAD_CAMERA, self.pile)

    def on_table(self, depth: np.ndarray, camera) -> np.ndarray:
        """Pixels (H, W) bool that see the table top outside the baskets and, where
        ``config.reach_x`` is set, within that band of world x (where the arms reach down to
        the table) or, with ``config.reach_behind``, behind a basket from that x on."""
        points = camera.depth_to_points(depth)
        valid = np.isfinite(points[..., 2])
        table = self.workcell.table
        x, y = points[..., 0], points[..., 1]
        with np.errstate(invalid="ignore"):
            inside = (
                (x >= table.x_range[0]) & (x <= table.x_range[1])
                & (y >= table.y_range[0]) & (y <= table.y_range[1])
            )  # fmt: skip
            near_basket = np.zeros(depth.shape, dtype=bool)
            # only what lies within a basket's walls is left out: cloth hanging over a wall
            # onto the table is picked again (a 3 cm margin left such items on the table,
            # unseen, in 2 of 10 held-out episodes); the walls' outer faces, which the camera
            # sees from above at a slant, lie on the box's boundary and the back-projection
            # puts them 1e-7 m outside it: WALL_FACE_TOLERANCE leaves them out (cloth on a
            # face is seen its radius or more away from it)
            for low, high in self.baskets.values():
                near_basket |= np.all(
                    (points[..., :2] >= low[:2] - WALL_FACE_TOLERANCE)
                    & (points[..., :2] <= high[:2] + WALL_FACE_TOLERANCE),
                    axis=-1,
                )
            reach = self.config.reach_x
            if reach is not None:
                band = (x >= reach[0]) & (x <= reach[1])
                behind = self.config.reach_behind
                if behind is not None:
                    # cloth that slid over a basket's back wall lies on the table behind it,
                    # seen (the wall hides only its outer face), where the arm on that side
                    # reaches down further back than in front of Baxter
                    for low, high in self.baskets.values():
                        band |= (x >= behind) & (x < low[0]) & (y >= low[1]) & (y <= high[1])
                inside &= band
        return valid & inside & ~near_basket

    def on_rim(self, depth: np.ndarray, camera) -> np.ndarray:
        """Pixels (H, W) bool that see cloth lying over a basket's rim: within
        ``config.rim_band`` inside a basket's walls and seen above the rim (cloth on a wall's
        top lies its radius, 3 mm, or more above it; the bare top is seen at the rim).

        An item let go of over the basket can come to hang over a wall, most of it outside
        (beyond the arms' reach where it is the front wall): the part on the rim is where it
        is grasped again.
        """
        points = camera.depth_to_points(depth)
        x, y, z = points[..., 0], points[..., 1], points[..., 2]
        band = self.config.rim_band
        rim = np.zeros(depth.shape, dtype=bool)
        with np.errstate(invalid="ignore"):
            above = z > self.rim_z + RIM_CLEARANCE
            for low, high in self.baskets.values():
                within = (x >= low[0]) & (x <= high[0]) & (y >= low[1]) & (y <= high[1])
                core = (
                    (x > low[0] + band) & (x < high[0] - band)
                    & (y > low[1] + band) & (y < high[1] - band)
                )  # fmt: skip
                rim |= within & ~core & above
        return rim

    def near_walls(self, depth: np.ndarray, camera, reach: float) -> np.ndarray:
        """Pixels (H, W) bool that see cloth in a basket within ``reach`` (m) of its walls'
        outer faces: inside its walls and seen above its floor (by more than
        :data:`RIM_CLEARANCE`), or on its rim (:meth:`on_rim`). The bare walls are left out:
        their tops are seen at the rim, their inner faces on the faces' planes."""
        points = camera.depth_to_points(depth)
        x, y, z = points[..., 0], points[..., 1], points[..., 2]
        floor_top = self.table_top_z + self.workcell.basket.wall
        wall = self.workcell.basket.wall + WALL_FACE_TOLERANCE
        ring = np.zeros(depth.shape, dtype=bool)
        with np.errstate(invalid="ignore"):
            for low, high in self.baskets.values():
                within = (
                    (x > low[0] + wall) & (x < high[0] - wall)
                    & (y > low[1] + wall) & (y < high[1] - wall)
                )  # fmt: skip
                core = (
                    (x > low[0] + reach) & (x < high[0] - reach)
                    & (y > low[1] + reach) & (y < high[1] - reach)
                )  # fmt: skip
                ring |= within & ~core
            ring &= z > floor_top + RIM_CLEARANCE
        return ring | self.on_rim(depth, camera)

    def in_basket(self, depth: np.ndarray, camera) -> np.ndarray:
        """Pixels (H, W) bool that see cloth lying in a basket where the gripper goes down
        freely: within its walls, at least ``config.basket_margin`` from their outer faces,
        seen above its floor (by more than :data:`RIM_CLEARANCE`: cloth lies its 3 mm radius or
        more above the floor, the bare floor is seen on it).

        Together with :meth:`on_rim` this finds the item hanging over a wall (40-80 % of its
        vertices inside the basket, tuning piles and the trial records, README): its part on
        the rim is about a centimetre of wall top, too little to pick, but the part inside is
        where it is lifted back into the basket from
        (:meth:`graphcloth.pipeline.storing.run_store_episode`).
        """
        points = camera.depth_to_points(depth)
        x, y, z = points[..., 0], points[..., 1], points[..., 2]
        margin = self.config.basket_margin
        floor_top = self.table_top_z + self.workcell.basket.wall
        inside = np.zeros(depth.shape, dtype=bool)
        with np.errstate(invalid="ignore"):
            for low, high in self.baskets.values():
                inside |= (
                    (x > low[0] + margin) & (x < high[0] - margin)
                    & (y > low[1] + margin) & (y < high[1] - margin)
                )  # fmt: skip
            inside &= z > floor_top + RIM_CLEARANCE
        return inside

    def over_wall(self, depth: np.ndarray, camera) -> np.ndarray:
        """Pixels (H, W) bool that see cloth inside a basket (:meth:`in_basket`) within
        :data:`OVERHANG_REACH` of a wall that cloth is seen hanging over: more than
        :data:`OVERHANG_PIXELS` seen outside the wall's outer face, within
        :data:`OVERHANG_BAND` of it and higher than :data:`HANGING_HEIGHT` over the table.

        An item let go of over a basket whose hanging part dragged over a wall hangs below
        the rim on the wall's outside: the camera sees next to nothing of it on the wall's top
        (:meth:`on_rim`) but sees the face it hangs down (for the inner walls, which face the
        camera). Its part inside the basket is where it is grasped again and lifted out of
        the wall's way (:meth:`graphcloth.pipeline.storing.run_store_episode`).
        """
        points = camera.depth_to_points(depth)
        inside = self.in_basket(depth, camera)
        hung = np.zeros(depth.shape, dtype=bool)
        with np.errstate(invalid="ignore"):
            high_enough = points[..., 2] > self.table_top_z + HANGING_HEIGHT
            for low, high in self.baskets.values():
                for axis in (0, 1):
                    other = 1 - axis
                    along = (points[..., other] >= low[other]) & (points[..., other] <= high[other])
                    for face, outward in ((low[axis], -1.0), (high[axis], 1.0)):
                        beyond = outward * (points[..., axis] - face)
                        seen = along & high_enough & (beyond > WALL_FACE_TOLERANCE)
                        if (seen & (beyond <= OVERHANG_BAND)).sum() <= OVERHANG_PIXELS:
                            continue
                        hung |= inside & (-beyond <= OVERHANG_REACH)
        return hung

    def wall_view(self, arm: str):
        """The basket view of ``arm``'s basket (:class:`~robots.pile_view.PileView`): the
        overhead camera moved for the picture to :data:`WALL_VIEW_HEIGHT` over that basket's
        centre, looking straight down as over the pile (then put back)."""
        import mujoco

        from robots.scene import OVERHEAD_CAMERA

        model, data = self.simulation.model, self.simulation.data
        index = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, OVERHEAD_CAMERA)
        pose = np.eye(4)
        # the pile's camera looks straight down: the same orientation over the basket
        pose[:3, :3] = data.cam_xmat[index].reshape(3, 3)
        pose[:3, 3] = [*self.basket_xy(arm), self.table_top_z + WALL_VIEW_HEIGHT]
        return self._overhead_from(pose)

    def hang_view(self, arm: str):
        """The hang view of what ``arm`` holds (:class:`~robots.pile_view.PileView`): the
        overhead camera moved for the picture to
        :data:`~graphcloth.pipeline.store_hang.HANG_VIEW_DISTANCE` in front of the arm's grasp
        frame (world +x), looking back along world -x, level, at the height halfway between
        the grasp frame and the rim (then put back), as a depth camera beside the workcell
        would see the cloth hanging from the gripper."""
        from graphcloth.pipeline.store_hang import HANG_VIEW_DISTANCE

        grasp = self.grasp_site(arm)[:3, 3]
        pose = np.eye(4)
        # MuJoCo's camera looks along its -z with +y up: -z = world -x, +y = world +z
        pose[:3, :3] = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
        pose[:3, 3] = [grasp[0] + HANG_VIEW_DISTANCE, grasp[1], (grasp[2] + self.rim_z) / 2.0]
        return self._overhead_from(pose)

    def _overhead_from(self, pose: np.ndarray):
        """The overhead camera's view (:class:`~robots.pile_view.PileView`) with the camera
        moved to ``pose`` (world, (4, 4)) for the picture and put back after."""
        from graphcloth.sorting.episode_scene import moved_camera
        from robots.scene import OVERHEAD_CAMERA

        model, data = self.simulation.model, self.simulation.data
        with moved_camera(model, data, OVERHEAD_CAMERA, pose):
            return self._overhead.render(data, OVERHEAD_CAMERA, self.pile)

    def over_walls(self, depth: np.ndarray, camera, arm: str) -> np.ndarray:
        """Pixels (H, W) bool that see cloth over a wall of ``arm``'s basket: on a wall's top
        (within its thickness, above the rim by more than :data:`RIM_CLEARANCE`) or outside
        its outer faces within :data:`OVERHANG_BAND`, above the table top by more than
        :data:`RIM_CLEARANCE` (the bare table is seen on its top, cloth its 3 mm radius or
        more above it).

        Seen from over the basket (:meth:`wall_view`), an item let go of that came to hang
        over a wall shows on the wall's top and, where it drapes out, on the table beside it;
        the cloth stored inside shows on neither unless it crosses a wall too.
        """
        points = camera.depth_to_points(depth)
        x, y, z = points[..., 0], points[..., 1], points[..., 2]
        low, high = self.baskets[arm]
        wall = self.workcell.basket.wall

        def within(grow: float) -> np.ndarray:
            # the basket's footprint grown by ``grow`` m on every side, edges included
            return (
                (x >= low[0] - grow) & (x <= high[0] + grow)
                & (y >= low[1] - grow) & (y <= high[1] + grow)
            )  # fmt: skip

        with np.errstate(invalid="ignore"):
            inner = (
                (x > low[0] + wall) & (x < high[0] - wall)
                & (y > low[1] + wall) & (y < high[1] - wall)
            )  # fmt: skip
            on_top = within(0.0) & ~inner & (z > self.rim_z + RIM_CLEARANCE)
            # a wall's outer face seen at a slant back-projects onto its plane: left out
            # (WALL_FACE_TOLERANCE), as in on_table
            beside = (
                within(OVERHANG_BAND)
                & ~within(WALL_FACE_TOLERANCE)
                & (z > self.table_top_z + RIM_CLEARANCE)
            )
        return on_top | beside

    def cloth_seen(self, depth: np.ndarray, camera) -> np.ndarray:
        """Pixels (H, W) bool that see cloth: within a basket's walls above its floor, on a
        wall's top above the rim, elsewhere above the table top (each by more than
        :data:`RIM_CLEARANCE`: the bare surfaces are seen on them, cloth its 3 mm radius or
        more above)."""
        points = camera.depth_to_points(depth)
        x, y, z = points[..., 0], points[..., 1], points[..., 2]
        wall = self.workcell.basket.wall
        floor_top = self.table_top_z + wall
        with np.errstate(invalid="ignore"):
            above = z > self.table_top_z + RIM_CLEARANCE
            for low, high in self.baskets.values():
                foot = (
                    (x >= low[0] - WALL_FACE_TOLERANCE) & (x <= high[0] + WALL_FACE_TOLERANCE)
                    & (y >= low[1] - WALL_FACE_TOLERANCE) & (y <= high[1] + WALL_FACE_TOLERANCE)
                )  # fmt: skip
                inner = (
                    (x > low[0] + wall) & (x < high[0] - wall)
                    & (y > low[1] + wall) & (y < high[1] - wall)
                )  # fmt: skip
                above &= ~foot | (inner & (z > floor_top + RIM_CLEARANCE))
                above |= foot & ~inner & (z > self.rim_z + RIM_CLEARANCE)
        return above

    def beside_basket(self, depth: np.ndarray, camera, arm: str) -> np.ndarray:
        """Pixels (H, W) bool that see cloth on the table beside ``arm``'s basket: outside its
        footprint by more than :data:`OUTSIDE_MARGIN` (the open fingers clear the wall's
        outer face), within :data:`REPAIR_REACH` of it, on the table's extent outside the
        other basket, above the table top by more than :data:`RIM_CLEARANCE` (the bare table
        is seen on its top).

        With ``StoreConfig.wall_repair``, where an item hangs over a wall from inside the
        basket onto the table, this is its part outside, where no stored cloth lies.
        """
        points = camera.depth_to_points(depth)
        x, y, z = points[..., 0], points[..., 1], points[..., 2]
        margin = OUTSIDE_MARGIN
        table = self.workcell.table

        def within(low, high, grow: float) -> np.ndarray:
            return (
                (x >= low[0] - grow) & (x <= high[0] + grow)
                & (y >= low[1] - grow) & (y <= high[1] + grow)
            )  # fmt: skip

        with np.errstate(invalid="ignore"):
            low, high = self.baskets[arm]
            near = within(low, high, REPAIR_REACH) & ~within(low, high, margin)
            near &= (x >= table.x_range[0]) & (x <= table.x_range[1])
            near &= (y >= table.y_range[0]) & (y <= table.y_range[1])
            for other, (a, b) in self.baskets.items():
                if other != arm:
                    near &= ~within(a, b, margin)
            near &= z > self.table_top_z + RIM_CLEARANCE
        return near

    def wall_parts(self, depth: np.ndarray, camera, arm: str) -> np.ndarray:
        """Labels (H, W) int of the cloth hanging over ``arm``'s basket's walls and its part
        inside, in the basket view (:meth:`wall_view`): each connected part of the cloth seen
        inside the basket (:meth:`in_basket`) within :data:`WALL_VIEW_REACH` of cloth seen
        over a wall (:meth:`over_walls`) is one label, together with that cloth over the wall
        near it (the hanging length a carry lifts clear of the rim). 0 elsewhere.

        Returns
        -------
        np.ndarray of int32, shape (H, W)
        """
        from scipy.ndimage import label
        from scipy.spatial import cKDTree

        points = camera.depth_to_points(depth)
        over = self.over_walls(depth, camera, arm)
        low, high = self.baskets[arm]
        inside = self.in_basket(depth, camera)
        with np.errstate(invalid="ignore"):
            inside &= np.all((points[..., :2] >= low[:2]) & (points[..., :2] <= high[:2]), axis=-1)
        labels = np.zeros(depth.shape, dtype=np.int32)
        if over.sum() <= OVERHANG_PIXELS or not inside.any():
            return labels
        tree = cKDTree(points[over][:, :2])
        near = np.zeros(depth.shape, dtype=bool)
        rows, cols = np.nonzero(inside)
        reach = tree.query(points[rows, cols, :2], distance_upper_bound=WALL_VIEW_REACH)[0]
        near[rows[np.isfinite(reach)], cols[np.isfinite(reach)]] = True
        parts, count = label(near, structure=np.ones((3, 3)))
        if count == 0:
            return labels
        # the cloth over the wall goes with the part inside nearest to it
        part_rows, part_cols = np.nonzero(parts)
        nearest = cKDTree(points[part_rows, part_cols, :2])
        over_rows, over_cols = np.nonzero(over)
        gap, index = nearest.query(
            points[over_rows, over_cols, :2], distance_upper_bound=WALL_VIEW_REACH
        )
        close = np.isfinite(gap)
        labels[over_rows[close], over_cols[close]] = parts[
            part_rows[index[close]], part_cols[index[close]]
        ]
        return np.where(parts > 0, parts, labels).astype(np.int32)

    def video_frame(self) -> np.ndarray:
        """RGB frame (H, W, 3) uint8 from the video camera."""
        from graphcloth.pipeline.workcell import VIDEO_CAMERA

        return self._video.rgb(self.simulation.data, VIDEO_CAMERA)

    def close(self) -> None:
        """Release the renderers' OpenGL contexts."""
        self._overhead.close()
        self._video.close()

    def __enter__(self) -> StoreScene:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
