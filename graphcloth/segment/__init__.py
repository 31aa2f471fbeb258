"""Segmentation of cloth piles into cloth areas, with suppressed false discoveries.

Every method has one interface (:class:`~graphcloth.segment.interface.Segmenter`): an RGB
image (optionally depth) in, a :class:`~graphcloth.segment.interface.Segmentation` out — an
integer label image (0 = not cloth or not sure, 1..K = cloth areas) and a confidence per area.

Modules, one job each: ``interface`` (the result type and the protocol), ``data`` (pile scenes
and the loader of rendered pile datasets), ``synthetic`` (the 2-D stand-in pile source),
``encoder`` (the ViT-S/16-architecture patch encoder, DINO checkpoints), ``pretrain``
(masked-image pretraining of the encoder on piles), ``pseudo_labels`` (k-means on cosine
distance, ``M_D``, ``M_W``), ``decoder`` (CNN + upsampling), ``losses`` (the ``M_W``-weighted
cross-entropy), ``refine`` (class maps -> areas: depth steps, edge bands, unsure areas),
``regions`` (fragment votes between colour edges and depth steps), ``joining`` (fragments of
one look joined by their patch embeddings), ``settings`` (the network
segmenters' settings), ``methods`` (the network segmenter, the reference method and its
unweighted baseline), ``felzenszwalb`` and ``supervised`` (the other baselines), ``metrics``
(Hungarian matching, FDR, coverage, IoU, pixel accuracy), ``calibrate`` (area-confidence
thresholds chosen on tuning scenes), ``experiment`` and ``runs`` (the study's Table 1 analogue,
one trial per method) and ``areas`` (area -> mask -> contour / skeleton graphs with depth on
the nodes).

``import graphcloth.segment`` stays light: torch is imported by the modules that train or run
a network.
"""
