"""Garment category names shared by the API, the CLI and JSON files."""

from robots.checks import ArgumentValueError

CATEGORIES: tuple[str, ...] = (
    "short-sleeve-top",
    "long-sleeve-top",
    "long-sleeve-outwear",
    "vest",
    "shorts",
    "trousers",
    "skirt",
    "short-sleeve-dress",
    "vest-dress",
    "socks",
    "underwear",
)

# The 9 categories of the "Rep-fashion" subset of DeepFashion2.
REP_FASHION_CATEGORIES: tuple[str, ...] = CATEGORIES[:9]


def check_category(category: str) -> str:
    """Return `category` unchanged if it is a known category name.

    Raises
    ------
    ValueError
        If `category` is not one of :data:`CATEGORIES`; the message lists the valid names.
    """
    if not isinstance(category, str) or category not in CATEGORIES:
        raise ArgumentValueError(
            f"unknown garment category {category!r}; valid categories: {', '.join(CATEGORIES)}"
        )
    return category
