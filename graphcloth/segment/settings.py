"""The settings of the network segmenters: training, and how classes become areas."""

from __future__ import annotations

from dataclasses import dataclass

from robots.checks import ArgumentTypeError, ArgumentValueError, check_integer, check_number


@dataclass(frozen=True)
class SegmenterConfig:
    """Training and inference settings of the network methods.

    Attributes
    ----------
    clusters : int, k-means clusters K (pseudo-label classes)
    epochs : int, decoder training epochs (the study: 50)
    batch_size : int (the study: 16)
    decoder_lr, encoder_lr : float, Adam learning rates (the study: 0.01 and 1e-4); an
        ``encoder_lr`` of 0 freezes the encoder (its features are then computed once: quick
        runs on 2 CPU cores, 5 times faster per step)
    working_size : (width, height), pixels, multiples of 16; images (or their ``roi``) are
        resized to it
    roi : (x, y, width, height) or None
        The workspace: only this box of the input (pixels) is segmented, the rest is 0. A
        fixed camera over a fixed table makes it a setting of the workcell, not of a scene.
    threshold : float in [0, 1), least class probability for a pixel to be claimed (0.5: on
        the training piles, with the depth-step bands, 0.8 lost a quarter of the coverage for
        half a point of mFDR)
    min_area : float in [0, 1), least area as a share of the image's pixels
    table_tolerance : float, metres
        (see :func:`~graphcloth.segment.pseudo_labels.background_clusters`)
    boundary_px : int, width of the supervised model's item-boundary class, working pixels
    depth_step_m : float >= 0, metres; with a depth image, areas are cut where neighbouring
        pixels' depths differ by more than this (layered items; 0 = no depth splitting), see
        :func:`~graphcloth.segment.refine.split_areas`
    margin_px : int >= 0, band left at 0 along class changes and depth steps, input pixels
    min_confidence : float in [0, 1], least mean certainty of a kept area
    drop_table : bool, with a depth image, pixels within ``table_tolerance`` of the table's
        depth (or beyond it) are not claimed
    fill_purity : float in (0, 1] or None
        With a depth image: a cloth region without depth steps inside takes, at all its
        pixels, the class of at least this share of its claimed pixels, if at least
        ``fill_support`` of it is claimed (:func:`~graphcloth.segment.refine.fill_depth_regions`;
        None = no filling)
    fill_support : float in [0, 1]
    fragment_delta_e : float > 0 or None
        With a depth image: the cloth is cut into fragments at colour edges (CIE Lab Delta E
        above this between neighbours) and depth steps, and each fragment takes the class its
        claimed pixels vote for (:mod:`graphcloth.segment.regions`; None = no voting)
    fragment_blur_px : int >= 0, Gaussian radius before the colour edges, input pixels
    fragment_purity : float in (0, 1], least share of a fragment's claimed pixels its class holds
    fragment_support : float in [0, 1], least share of a fragment's pixels claimed
    fragment_min_px : int >= 1, smaller fragments are not claimed, input pixels
    fragment_areas : bool
        With fragment votes: every fragment whose pixels are cloth (share >=
        ``fragment_support`` with cloth probability >= ``threshold``) is an area of its own,
        and an area's confidence is its mean cloth probability (the summed probability of the
        cloth classes): the classes decide what is cloth, the image's edges where items end.
        For a decoder whose classes do not follow the items' looks
    fragment_join_steps : bool
        With fragment votes: one class's fragments on both sides of a depth step join into
        one area (an item folded over itself stays whole, but two items of one look lying on
        each other merge); False keeps every depth step as a cut
    cloth_from_depth : bool
        With ``fragment_areas``: every fragment above the table (depth) is a candidate area,
        not only those the decoder calls cloth; the decoder's cloth probability is then only
        the areas' confidence, which the calibrated ``min_confidence`` thresholds (items
        whose look fell into a background cluster are no longer dropped before that)
    fragment_join : float in [-1, 1] or None
        With ``fragment_areas``: neighbouring fragments whose mean patch embeddings have at
        least this cosine similarity join into one area
        (:func:`~graphcloth.segment.joining.join_fragments`; None = no joining)
    fragment_texture_join : float in [-1, 1] or None
        With ``fragment_join``: groups where colour edges are dense (a checked or striped
        fabric, :func:`~graphcloth.segment.regions.edge_density` at least 0.4 within 5 px) join
        at this similarity where it is below ``fragment_join`` (``texture_similarity`` of
        :func:`~graphcloth.segment.joining.join_fragments`); None: no such joins
    fragment_texture_delta_e : float > 0 or None
        With ``fragment_join``: groups where colour edges are dense also join, whatever their
        embeddings' similarity, where the mean colours around their pixels (within
        ``fragment_texture_radius_px``, :func:`~graphcloth.segment.regions.local_colours`)
        are within this CIE76 distance: one patterned fabric's two colours, mixed
        (``mixture_delta_e`` of :func:`~graphcloth.segment.joining.join_fragments`); None:
        no such joins
    fragment_texture_radius_px : int >= 1, input pixels
    fragment_texture_steps : bool, with ``fragment_texture_delta_e``: those joins also across
        a depth step (``mixture_steps`` of :func:`~graphcloth.segment.joining.join_fragments`)
    fragment_texture_density : float in [0, 1], least mean colour-edge density of both groups
        for a texture join (``texture_density`` of
        :func:`~graphcloth.segment.joining.join_fragments`)
    fragment_join_step_share : float in [0, 1], most share of a shared boundary at a depth
        step for a join
    fragment_fold_join : float in [-1, 1] or None
        With ``fragment_join``: groups whose boundary is at a depth step still join (an item
        folded over itself) when their mean patch embeddings are at least this alike and the
        mean depth difference across their boundary is at most ``fragment_fold_gap_m``
        (:func:`~graphcloth.segment.joining.join_fragments`; None = never across a step)
    fragment_fold_gap_m : float > 0, metres
    fragment_join_reach_px : int >= 1, fragments this close are neighbours that may join,
        pixels (:func:`~graphcloth.segment.joining.fragment_pairs`)
    fragment_piece_px : int >= 1 or None
        With ``fragment_join``: a group of fewer input pixels than this joins a large
        single-coloured group by look only where their mean colours lie within
        ``fragment_piece_delta_e`` (``piece_px`` of
        :func:`~graphcloth.segment.joining.join_fragments`); None: no such test
    fragment_piece_delta_e : float > 0, CIE76
    fragment_period_delta_e : float > 0 or None
        With ``fragment_join``: after the joins, a group whose own fragments show a colour
        pair (two stripes) takes in a neighbour across a flat boundary where at least
        ``fragment_period_share`` of their boundary lies between that pair's two colours,
        each within this CIE76 distance (a stripe's period:
        :func:`~graphcloth.segment.period_joins.period_joins`); None: none
    fragment_period_share : float in (0, 1]
    fragment_link_confidence : bool
        With ``fragment_join``: a joined area's confidence is the lesser of its mean cloth
        probability and the confidence in its weakest join
        (:func:`~graphcloth.segment.joining.link_confidence`), so that the calibrated
        ``min_confidence`` drops doubtful joined areas first
    fragment_fill_px : int >= 0, with ``fragment_areas``: unclaimed cloth pixels off the
        depth steps within this distance of an area take its label, pixels
    fragment_between_px : int >= 0, with ``fragment_areas``: unclaimed cloth pixels off the
        depth steps that have one area on both sides within this distance along their row or
        column take its label (after ``fragment_fill_px``,
        :func:`~graphcloth.segment.edge_fills.fill_between`; 0: none)
    fragment_step_fill : bool
        With ``fragment_areas``: the depth-step pixels on the nearer side of a step (the
        upper item's occluding edge) take the label of their own layer's neighbouring area
        (:func:`~graphcloth.segment.step_fills.fill_upper_edges`)
    fragment_far_fill : bool
        With ``fragment_areas``: the depth-step pixels on the farther side of a step take the
        label of their own layer's neighbouring area where their colour is within
        ``fragment_delta_e`` of it and closer to it than to the nearer side's
        (:func:`~graphcloth.segment.step_fills.fill_lower_edges`); without it that side stays 0
    """

    clusters: int = 24
    epochs: int = 50
    batch_size: int = 16
    decoder_lr: float = 0.01
    encoder_lr: float = 1e-4
    working_size: tuple[int, int] = (320, 240)
    roi: tuple[int, int, int, int] | None = None
    threshold: float = 0.5
    min_area: float = 0.002
    table_tolerance: float = 0.004
    boundary_px: int = 2
    depth_step_m: float = 0.004
    margin_px: int = 1
    min_confidence: float = 0.0
    drop_table: bool = True
    fill_purity: float | None = None
    fill_support: float = 0.3
    fragment_delta_e: float | None = None
    fragment_blur_px: int = 0
    fragment_purity: float = 0.9
    fragment_support: float = 0.3
    fragment_min_px: int = 4
    fragment_areas: bool = False
    fragment_join_steps: bool = False
    cloth_from_depth: bool = False
    fragment_join: float | None = None
    fragment_texture_join: float | None = None
    fragment_texture_delta_e: float | None = None
    fragment_texture_radius_px: int = 6
    fragment_texture_density: float = 0.4
    fragment_texture_steps: bool = False
    fragment_join_step_share: float = 0.05
    fragment_fold_join: float | None = None
    fragment_fold_gap_m: float = 0.005
    fragment_join_reach_px: int = 4
    fragment_piece_px: int | None = None
    fragment_piece_delta_e: float = 10.0
    fragment_period_delta_e: float | None = None
    fragment_period_share: float = 0.5
    fragment_link_confidence: bool = False
    fragment_fill_px: int = 0
    fragment_between_px: int = 0
    fragment_step_fill: bool = False
    fragment_far_fill: bool = False

    def __post_init__(self) -> None:
        if any(s % 16 or not 32 <= s <= 4096 for s in self.working_size):
            raise ArgumentValueError(
                f"working_size must be multiples of 16 in [32, 4096], got {self.working_size}"
            )
        if self.roi is not None and (len(self.roi) != 4 or min(self.roi[2:]) < 16):
            raise ArgumentValueError(
                f"roi must be (x, y, width >= 16, height >= 16), got {self.roi}"
            )
        if not 0.0 <= self.threshold < 1.0:
            raise ArgumentValueError(f"threshold must be in [0, 1), got {self.threshold}")
        if not 0.0 <= self.min_area < 1.0:
            raise ArgumentValueError(f"min_area must be in [0, 1), got {self.min_area}")
        if self.depth_step_m < 0 or self.margin_px < 0:
            raise ArgumentValueError(
                f"depth_step_m and margin_px must be >= 0, got {self.depth_step_m}, "
                f"{self.margin_px}"
            )
        if not 0.0 <= self.min_confidence <= 1.0:
            raise ArgumentValueError(f"min_confidence must be in [0, 1], got {self.min_confidence}")
        if self.fill_purity is not None and not 0.0 < self.fill_purity <= 1.0:
            raise ArgumentValueError(
                f"fill_purity must be in (0, 1] or None, got {self.fill_purity}"
            )
        if not 0.0 <= self.fill_support <= 1.0:
            raise ArgumentValueError(f"fill_support must be in [0, 1], got {self.fill_support}")
        if self.fragment_delta_e is not None:
            check_number(self.fragment_delta_e, "fragment_delta_e", minimum=0.0, low_open=True)
        check_integer(self.fragment_blur_px, "fragment_blur_px", minimum=0)
        check_number(
            self.fragment_purity, "fragment_purity", minimum=0.0, maximum=1.0, low_open=True
        )
        check_number(self.fragment_support, "fragment_support", minimum=0.0, maximum=1.0)
        check_integer(self.fragment_min_px, "fragment_min_px", minimum=1)
        if not isinstance(self.fragment_areas, bool):
            raise ArgumentTypeError(f"fragment_areas must be a bool, got {self.fragment_areas!r}")
        if not isinstance(self.cloth_from_depth, bool):
            raise ArgumentTypeError(
                f"cloth_from_depth must be a bool, got {self.cloth_from_depth!r}"
            )
        if self.fragment_join is not None:
            check_number(self.fragment_join, "fragment_join", minimum=-1.0, maximum=1.0)
        if self.fragment_texture_join is not None:
            check_number(
                self.fragment_texture_join, "fragment_texture_join", minimum=-1.0, maximum=1.0
            )
        if self.fragment_texture_delta_e is not None:
            check_number(
                self.fragment_texture_delta_e, "fragment_texture_delta_e", minimum=0.0,
                low_open=True,
            )  # fmt: skip
        check_integer(self.fragment_texture_radius_px, "fragment_texture_radius_px", minimum=1)
        if not isinstance(self.fragment_texture_steps, bool):
            raise ArgumentTypeError(
                f"fragment_texture_steps must be a bool, got {self.fragment_texture_steps!r}"
            )
        check_number(
            self.fragment_texture_density, "fragment_texture_density", minimum=0.0, maximum=1.0
        )
        check_number(
            self.fragment_join_step_share, "fragment_join_step_share", minimum=0.0, maximum=1.0
        )
        if self.fragment_fold_join is not None:
            check_number(self.fragment_fold_join, "fragment_fold_join", minimum=-1.0, maximum=1.0)
        check_number(self.fragment_fold_gap_m, "fragment_fold_gap_m", minimum=0.0, low_open=True)
        check_integer(self.fragment_fill_px, "fragment_fill_px", minimum=0)
        check_integer(self.fragment_between_px, "fragment_between_px", minimum=0)
        check_integer(self.fragment_join_reach_px, "fragment_join_reach_px", minimum=1)
        if self.fragment_piece_px is not None:
            check_integer(self.fragment_piece_px, "fragment_piece_px", minimum=1)
        check_number(
            self.fragment_piece_delta_e, "fragment_piece_delta_e", minimum=0.0, low_open=True
        )
        if self.fragment_period_delta_e is not None:
            check_number(
                self.fragment_period_delta_e, "fragment_period_delta_e", minimum=0.0,
                low_open=True,
            )  # fmt: skip
            if not self.fragment_areas:
                raise ArgumentValueError("fragment_period_delta_e needs fragment_areas")
        check_number(
            self.fragment_period_share, "fragment_period_share", minimum=0.0, maximum=1.0,
            low_open=True,
        )  # fmt: skip
        if not isinstance(self.fragment_link_confidence, bool):
            raise ArgumentTypeError(
                f"fragment_link_confidence must be a bool, got {self.fragment_link_confidence!r}"
            )
        if not isinstance(self.fragment_step_fill, bool):
            raise ArgumentTypeError(
                f"fragment_step_fill must be a bool, got {self.fragment_step_fill!r}"
            )
        if not isinstance(self.fragment_far_fill, bool):
            raise ArgumentTypeError(
                f"fragment_far_fill must be a bool, got {self.fragment_far_fill!r}"
            )
        if self.fragment_far_fill and not (self.fragment_areas and self.fragment_delta_e):
            raise ArgumentValueError("fragment_far_fill needs fragment_areas and fragment_delta_e")
        if self.fragment_between_px and not self.fragment_areas:
            raise ArgumentValueError("fragment_between_px needs fragment_areas")
        if not isinstance(self.fragment_join_steps, bool):
            raise ArgumentTypeError(
                f"fragment_join_steps must be a bool, got {self.fragment_join_steps!r}"
            )


#: the settings the training functions use unless told
DEFAULT_CONFIG = SegmenterConfig()
