"""The storage scene's table mask: the baskets' walls seen from above are not table to pick
from (their outer faces back-project onto the basket's boundary), the cloth on the table is."""

import numpy as np

from graphcloth.pipeline.store_config import StoreConfig
from graphcloth.pipeline.store_scene import StoreScene


def test_the_baskets_outer_wall_faces_are_left_out_and_the_cloth_kept():
    # a 1-item quick scene (about 10 s of CPU); the camera above the pile sees the faces of
    # both baskets' inner walls (y = -0.42 and 0.42 m), 1-12 cm above the table; no reach
    # band, so every cloth pixel is table to pick from
    config = StoreConfig(
        items=1, edge_length=0.08, image_size=(160, 120), video_size=(32, 32), reach_x=None
    )
    with StoreScene(config) as scene:
        view = scene.view()
        keep = scene.on_table(view.depth, view.camera)
        top = scene.table_top_z
        # the pile-side walls: the right basket's high y, the left basket's low y
        walls = (scene.baskets["right"][1][1], scene.baskets["left"][0][1])
    rows, cols = np.indices(view.depth.shape)
    world = view.camera.pixel_to_world(cols.ravel(), rows.ravel(), view.depth.ravel())
    world = world.reshape(*view.depth.shape, 3)
    raised = (world[..., 2] > top + 0.01) & (view.labels == 0)
    face = raised & np.isclose(world[..., 1:2], walls, atol=1e-4).any(axis=-1)
    assert face.sum() > 50, "the walls' faces are in view"
    assert not (keep & raised).any()
    cloth = view.labels > 0
    assert (keep & cloth).sum() == cloth.sum()
