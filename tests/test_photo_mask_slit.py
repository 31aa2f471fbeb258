"""The photograph mask keeps a slit of table between trousers' legs (it had filled it)."""

import numpy as np

from graphcloth.garments.states import sample_lying_garment
from graphcloth.photo_mask import estimate_garment_mask


def _image(slit: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A textured table, a garment on it, and a 3-pixel band of table colour in the garment:
    a slit open to the table (``slit``) or a stripe the garment closes round."""
    rng = np.random.default_rng(3)
    table = np.array([120.0, 90.0, 60.0])
    image = table + rng.normal(0.0, 3.0, (160, 160, 3))
    garment = np.zeros((160, 160), bool)
    garment[40:130, 50:110] = True
    band = np.zeros_like(garment)
    band[(40 if slit else 60) : 100, 79:82] = True
    image[garment & ~band] = (200.0, 60.0, 200.0) + rng.normal(0.0, 3.0, (3,))
    truth = garment & ~band if slit else garment
    return np.clip(image, 0, 255).astype(np.uint8), truth, band


def test_a_slit_open_to_the_table_stays_table():
    image, truth, band = _image(slit=True)
    mask = estimate_garment_mask(image).mask
    assert mask[band].mean() < 0.1
    assert (mask & truth).sum() / (mask | truth).sum() > 0.97


def test_a_table_coloured_stripe_inside_the_garment_stays_garment():
    image, truth, band = _image(slit=False)
    mask = estimate_garment_mask(image).mask
    assert mask[band].all()
    assert (mask & truth).sum() / (mask | truth).sum() > 0.97


def test_rendered_trousers_with_legs_swung_close_keep_their_slit():
    # Tuning seed 200019: the legs' slit had been filled (IoU 0.93), the shape taken for a towel.
    garment = sample_lying_garment("trousers", rng=200019, state="leg_swing").garment
    mask = estimate_garment_mask(garment.image).mask
    assert (mask & garment.mask).sum() / (mask | garment.mask).sum() > 0.98
