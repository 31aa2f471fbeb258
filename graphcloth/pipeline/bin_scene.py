"""The bin-picking scene: Baxter, a cart filled with settled garments, the drop-off mat, the
overhead RGB-D camera over the cart, the right arm's motion planner with the cart's walls."""

from __future__ import annotations

from typing import Any

import numpy as np

from graphcloth.pipeline.bin_config import BinPickConfig
from robots.rest import Rest, come_to_rest

__all__ = ["ARM", "BinScene", "cart_categories"]

#: The arm that picks: the cart stands at Baxter's front right.
ARM = "right"


def cart_categories(items: int) -> tuple[str, ...]:
    """The categories of a cart of ``items`` garments: the reference pile's, in turn."""
    from graphcloth.datasets.pile_scenes import REFERENCE_ITEMS

    return tuple(REFERENCE_ITEMS[k % len(REFERENCE_ITEMS)] for k in range(items))


class BinScene:
    """Baxter beside a cart of ``config.items`` settled garments (call ``close``).

    Attributes: ``config``, ``workcell`` (:func:`robots.cart.cart_workcell`), ``cart``,
    ``drop_off``, ``simulation``, ``pile`` (:class:`robots.pile.Pile`), ``items`` (the
    :class:`robots.pile.PileItem` of each garment), ``settled_s`` (simulated seconds of the
    fall: until every vertex is slower than 5 cm/s, with air drag), ``rest`` (the wait after
    it until the cloth is at rest, :meth:`come_to_rest`), ``home`` (the right arm's parked
    pose, out of the camera's view).
    """

    def __init__(self, config: BinPickConfig) -> None:
        import mujoco

        from graphcloth.datasets.pile_scenes import sample_pile_items
        from graphcloth.pipeline.workcell import VIDEO_CAMERA, pipeline_spec
        from robots.baxter import ARMS, PARKED_POSE, arm_joint_names
        from robots.cart import DropOff, cart_workcell, fill_cart, settle_cart
        from robots.pile import Pile
        from robots.pile_view import PileRenderer
        from robots.rendering import CameraRenderer
        from robots.simulation import Simulation

        self.config = config
        self.drop_off = DropOff()
        self.workcell = cart_workcell(drop_off=self.drop_off, image_size=config.image_size)
        self.cart = self.workcell.cart
        spec = pipeline_spec(self.workcell)
        rng = np.random.default_rng([config.seed, 16])
        self.items = sample_pile_items(
            cart_categories(config.items), rng, scale=config.scale,
            edge_length=config.edge_length,
        )  # fmt: skip
        pile_spec, _ = fill_cart(
            spec, self.cart, self.items, rng, look_seed=int(rng.integers(2**31))
        )
        model = spec.compile()
        hinges = [
            mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j)
            for j in range(model.njnt)
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE
        ]
        self.simulation = Simulation(model, hinges)
        q = self.simulation.joint_positions()
        for arm in ARMS:  # both arms parked, out of the camera's view
            for name, value in zip(arm_joint_names(arm), PARKED_POSE[arm], strict=True):
                q[self.simulation.joint_names.index(name)] = value
        self.simulation.set_joint_positions(q)
        self.home = np.array(PARKED_POSE[ARM], dtype=float)
        self.pile = Pile(model, self.simulation.data, pile_spec)
        self.pile.start()
        # the fall: slow enough that no garment pushes through another (robots.cart)
        self.settled_s = settle_cart(self.pile, self.simulation, air_drag=config.fall_air_drag)
        self.rest = self.come_to_rest()
        self._planner: Any = None
        width, height = config.image_size
        self._overhead = PileRenderer(model, height, width)
        video_width, video_height = config.video_size
        self._video = CameraRenderer(model, video_height, video_width)
        self._video_camera = VIDEO_CAMERA

    def come_to_rest(self) -> Rest:
        """Simulate the scene as it is (the robot still, no air drag, the working time step)
        until every cloth vertex moved less than ``config.rest_speed`` times
        ``config.rest_window_s`` over the last window (:func:`robots.rest.come_to_rest`,
        the window sliding by 0.05 s), or ``config.rest_cap_s`` has passed.

        Why a window: a vertex in contact jitters at a few mm/s on the spot, so its speed at
        an instant never drops to 1 mm/s; what the fingers meet is where the cloth has gone,
        its move over a window.

        Returns
        -------
        robots.rest.Rest
            Also when the cap is hit (``at_rest`` False; :meth:`~robots.rest.Rest.note`
            says so).
        """
        config = self.config
        return come_to_rest(
            self.simulation, self.pile.all_vertices, config.rest_cap_s,
            window_s=config.rest_window_s, rest_speed=config.rest_speed,
        )  # fmt: skip

    @property
    def planner(self):
        """The right arm's :class:`~planners.motion.MotionPlanner` (cart walls, stand, table,
        drop-off mat as obstacles)."""
        if self._planner is None:
            from planners.motion import MotionPlanner
            from robots.baxter import load_baxter
            from robots.scene import workcell_obstacles

            robot = load_baxter(ARM)
            robot = robot.add_obstacles(workcell_obstacles(self.workcell))
            self._planner = MotionPlanner(robot)
        return self._planner

    def arm_q(self) -> np.ndarray:
        """Current configuration of the right arm, radians (shape (7,))."""
        from robots.baxter import arm_joint_names

        names = list(self.simulation.joint_names)
        q = self.simulation.joint_positions()
        return np.array([q[names.index(n)] for n in arm_joint_names(ARM)])

    def grasp_site(self) -> np.ndarray:
        """World pose (4, 4) of the right gripper's grasp frame."""
        from robots.mujoco_baxter import grasp_site_name

        return self.simulation.site_pose(grasp_site_name(ARM))

    def in_cart(self) -> np.ndarray:
        """Which items lie in the cart, (K,) bool."""
        from robots.cart import items_inside

        return items_inside(self.pile.vertices(), self.cart)

    def on_drop_off(self) -> np.ndarray:
        """Which items lie mostly (>= half their vertices) over the drop-off mat, (K,) bool."""
        return np.array([self.drop_off.contains(v).mean() >= 0.5 for v in self.pile.vertices()])

    def coverage(self) -> float:
        """Share of the items still in the cart (what :func:`run_episode` tracks)."""
        return float(self.in_cart().mean())

    def view(self):
        """The overhead :class:`~robots.pile_view.PileView` (RGB, depth, ground-truth labels)."""
        from robots.scene import OVERHEAD_CAMERA

        return self._overhead.render(self.simulation.data, OVERHEAD_CAMERA, self.pile)

    def heights(self, view) -> np.ndarray:
        """World z of each pixel's 3-D point, (H, W) m (NaN where the depth is invalid)."""
        return view.camera.depth_to_points(view.depth)[..., 2]

    def cart_contents(
        self, view, *, above_floor: float = 0.002, off_walls: float = 0.008
    ) -> np.ndarray:
        """Pixels (H, W) bool whose 3-D point lies inside the cart's walls (more than
        ``off_walls`` m from them: the walls' inner faces are seen at their plane) and above
        its floor by more than ``above_floor`` m: what may be cloth in the cart."""
        from robots.cart import cart_interior

        depth = view.depth
        rows, cols = np.indices(depth.shape)
        valid = np.isfinite(depth) & (depth > 0)
        inside = np.zeros(depth.shape, dtype=bool)
        points = view.camera.pixel_to_world(cols[valid], rows[valid], depth[valid])
        low, high = cart_interior(self.cart)
        inside[valid] = np.all(points[:, :2] > low[:2] + off_walls, axis=1) & np.all(
            points[:, :2] < high[:2] - off_walls, axis=1
        )
        inside[valid] &= points[:, 2] > low[2] + above_floor
        return inside

    def wall_distance(self, points: np.ndarray) -> np.ndarray:
        """Horizontal distance of world points (N, 3) to the nearest inner wall, (N,) m
        (negative outside the walls)."""
        from robots.cart import cart_interior

        low, high = cart_interior(self.cart)
        xy = np.asarray(points, dtype=float)[:, :2]
        return np.min(np.concatenate([xy - low[:2], high[:2] - xy], axis=1), axis=1)

    def video_frame(self) -> np.ndarray:
        """RGB frame (H, W, 3) uint8 from the video camera."""
        return self._video.rgb(self.simulation.data, self._video_camera)

    def close(self) -> None:
        """Release the renderers' OpenGL contexts."""
        self._overhead.close()
        self._video.close()

    def __enter__(self) -> BinScene:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
