"""The predicate of the browser check "no raw Python values in tables"
(:func:`built_book.raw_value`, used by ``test_reader_layout``): what it flags and what it lets
through. Runs without the built book."""

from __future__ import annotations

import pytest
from built_book import raw_value


@pytest.mark.parametrize(
    "text, kind",
    [
        ("True", "a Python boolean"),
        (" False ", "a Python boolean"),
        ("false", "a Python boolean"),
        ("accurate radius per iteration: [0, 0, 0, 0]", "a Python list"),
        ("['A', 'H']", "a Python list"),
        ("[0.5, nan]", "a Python list"),
        ("(3, 3)", "a Python tuple"),
        ("(1,)", "a Python tuple"),
        ("{'beta': 0.5}", "a Python dict"),
        ("array([1, 2])", "a numpy repr"),
        ("np.float64(0.25)", "a numpy repr"),
        ("[0.  1.5 2. ]", "a numpy repr"),
    ],
)
def test_raw_values_are_flagged(text, kind):
    assert raw_value(text) == kind


@pytest.mark.parametrize(
    "text",
    [
        "holds",
        "does not hold",
        "yes",
        "False; run in Sensitivity",  # a config value in prose, read with its context
        "the accurate radius at iterations 0–7 is 0, 0, 1, 2",
        "(15,1)",  # the book's cell coordinates
        "corner (15,15)",
        "(4,2) (4,3) (2,4)",
        "[1]",  # a citation label
        "[paper], [choice]",
        "(x, y), x to the right",
        "p (paired t, Holm over 8)",
        "V₃ = 0.311, V₄ = 0.378",
        "42.5 %",
    ],
)
def test_words_and_numbers_pass(text):
    assert raw_value(text) is None
