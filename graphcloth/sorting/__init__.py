"""Laundry sorting by interactive perception: silhouette features, 1-NN, stereo top item.

The study's classifier compares a hanging item's silhouettes with a database of labelled
ones (:mod:`graphcloth.sorting.features`, :mod:`graphcloth.sorting.classify`); the item to pick
next is the pile's top region by stereo disparity (:mod:`graphcloth.sorting.stereo`,
:mod:`graphcloth.sorting.perception`), closed on by bobbing (:mod:`graphcloth.sorting.bobbing`);
:mod:`graphcloth.sorting.episode` runs the whole task with Baxter in MuJoCo
(``graphcloth sim sort``) and :mod:`graphcloth.sorting.experiment` re-runs the study's tables on
silhouettes captured in a bare rig (:mod:`robots.hanging`).
"""
