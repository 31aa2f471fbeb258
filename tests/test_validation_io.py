"""Images are input too: decompression bombs, grey+alpha, 16-bit and palette images, and
writes that cannot succeed (unknown extension, full device, float or empty arrays); the
garment-mask options and messages."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from PIL import Image
from test_validation_support import ODD_NUMBERS, PROPERTY, refused_naming, within

from graphcloth.garments import sample_garment
from graphcloth.io import (
    MAX_IMAGE_PIXELS,
    ImageReadError,
    OutputPathError,
    read_image,
    write_image,
)
from graphcloth.masks import MaskError, load_mask
from graphcloth.photo_mask import estimate_garment_mask
from robots.checks import ArgumentTypeError, ArgumentValueError


def _declared_png(path: Path, width: int, height: int) -> None:
    """A valid 1x1 PNG whose header is rewritten to declare ``width`` x ``height``."""
    Image.new("L", (1, 1)).save(path)
    data = bytearray(path.read_bytes())
    # IHDR: length (4) + b"IHDR" (4) at offset 8; width, height then 5 bytes; CRC after.
    data[16:24] = struct.pack(">II", width, height)
    data[29:33] = struct.pack(">I", zlib.crc32(bytes(data[12:29])))
    path.write_bytes(bytes(data))


@pytest.mark.parametrize(("width", "height"), [(20000, 20000), (9000, 9000), (1, 60_000_000)])
def test_decompression_bomb_is_refused_from_its_header(tmp_path, width, height):
    path = tmp_path / "bomb.png"
    _declared_png(path, width, height)
    assert path.stat().st_size < 100
    for read in (read_image, load_mask):
        with pytest.raises(ValueError, match="declares") as caught:
            read(path)
        assert str(MAX_IMAGE_PIXELS) in str(caught.value)
        assert str(width * height) in str(caught.value)


def test_grey_alpha_mask_counts_only_opaque_pixels(tmp_path):
    grey = np.full((40, 40), 200, np.uint8)  # grey everywhere, opaque only on the garment
    alpha = np.zeros((40, 40), np.uint8)
    alpha[10:30, 12:28] = 255
    path = tmp_path / "la.png"
    Image.fromarray(np.dstack([grey, alpha]), mode="LA").save(path)
    mask = load_mask(path)
    assert mask.sum() == 20 * 16 and mask[10:30, 12:28].all()
    with pytest.raises(ImageReadError, match="transparent"):
        read_image(path)


def test_opaque_alpha_is_dropped(tmp_path):
    rgba = np.zeros((8, 8, 4), np.uint8)
    rgba[..., 0], rgba[..., 3] = 90, 255
    path = tmp_path / "rgba.png"
    Image.fromarray(rgba, mode="RGBA").save(path)
    assert (read_image(path) == (90, 0, 0)).all()


def test_sixteen_bit_grey_is_scaled_not_clipped(tmp_path):
    values = np.array([[0, 257, 32896, 65535]], np.uint16)
    path = tmp_path / "wide.png"
    Image.fromarray(values).save(path)
    rgb = read_image(path)
    assert rgb.dtype == np.uint8 and rgb[0, :, 0].tolist() == [0, 1, 128, 255]
    assert (rgb[..., 0] == rgb[..., 2]).all()


def test_palette_image_reads_as_its_colours(tmp_path):
    image = Image.new("P", (6, 4))
    image.putpalette([10, 20, 30, 200, 100, 50] + [0] * 762)
    image.putpixel((2, 1), 1)
    path = tmp_path / "palette.png"
    image.save(path)
    rgb = read_image(path)
    assert rgb[1, 2].tolist() == [200, 100, 50] and rgb[0, 0].tolist() == [10, 20, 30]


def test_write_image_refusals_name_what_is_wrong(tmp_path):
    image = np.zeros((4, 4, 3), np.uint8)
    with pytest.raises(ArgumentValueError, match=r"\.xyz"):
        write_image(image, tmp_path / "out.xyz")
    with pytest.raises(ArgumentTypeError, match="float"):
        write_image(image.astype(float), tmp_path / "out.png")
    with pytest.raises(ArgumentValueError, match="empty"):
        write_image(np.zeros((0, 4, 3), np.uint8), tmp_path / "out.png")
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputPathError, match="file"):
        write_image(image, tmp_path / "file" / "out.png")
    full = tmp_path / "full.png"
    full.symlink_to("/dev/full")
    with pytest.raises(OutputPathError, match="full.png") as caught:
        write_image(image, full)
    assert "space" in str(caught.value).lower()
    write_image(image, tmp_path / "new" / "ok.png")
    assert read_image(tmp_path / "new" / "ok.png").shape == (4, 4, 3)


def test_garment_filling_the_frame_is_reported_as_such():
    # A close-up of one cloth: its weave everywhere, the frame included.
    weave = np.random.default_rng(0).integers(0, 12, size=(64, 64, 1))
    image = (np.array([30, 90, 200]) + weave).astype(np.uint8)
    with pytest.raises(MaskError, match="covers the frame"):
        estimate_garment_mask(image)
    # A small bright patch on it is below the least garment area: the same explanation.
    image[30:34, 30:34] = 250
    with pytest.raises(MaskError, match="covers the frame"):
        estimate_garment_mask(image)


@pytest.mark.parametrize(
    "option", ["border", "threshold", "min_area_fraction", "work_size", "min_confidence"]
)
@given(value=st.one_of(ODD_NUMBERS, st.just("x")))
@PROPERTY
def test_garment_mask_options_are_checked(option, value):
    image = sample_garment("vest", rng=0, image_size=(64, 64)).image
    result, error = within(estimate_garment_mask, image, **{option: value})
    if error is not None:
        refused_naming(error, option)
    else:
        assert result.mask.shape == (64, 64) and result.mask.any()
