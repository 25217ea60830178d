"""The rules every name of a system file follows, and the C macro folding of names.

Low level on purpose: the spec reader checks declarations with `identifier_problem`, the
model checks clashes after `macro_name` folding, and the C emitter builds its macros with
the same `macro_name`, so the three can never disagree.
"""

from __future__ import annotations

import keyword
import re
import unicodedata

MAX_NAME_LENGTH = 64  # characters in any declared name, the system's name included
IDENT = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")
KEYWORDS = frozenset(keyword.kwlist)  # Python's own words (None, True, lambda, if, ...)
NAME_RULE = "names start with a letter and use letters, digits and '_' (ASCII only)"


def macro_name(text: str) -> str:
    """`theta_dot` → `THETA_DOT`, `q[3]` → `Q_3`: upper case, every run of characters other
    than letters and digits one `_`, none at the ends."""
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_").upper()


def describe_character(ch: str) -> str:
    """`U+FF4D FULLWIDTH LATIN SMALL LETTER M` for 'ｍ'."""
    kind = {"Cc": "CONTROL CHARACTER", "Cs": "LONE SURROGATE"}.get(
        unicodedata.category(ch), "UNNAMED CHARACTER"
    )
    return f"U+{ord(ch):04X} {unicodedata.name(ch, kind)}"


def first_non_ascii(text: str) -> int:
    """The index of the first character of `text` outside ASCII, or -1."""
    for index, ch in enumerate(text):
        if ord(ch) > 127:
            return index
    return -1


def identifier_problem(text: str) -> tuple[int, str, str] | None:
    """Why `text` cannot be a name, as (character offset, message, hint); None if it can."""
    odd = first_non_ascii(text)
    if odd >= 0:
        return (
            odd,
            f"'{short(text)}' is not a valid name: it contains {describe_character(text[odd])}",
            f"{NAME_RULE}; a look-alike letter would read as another name",
        )
    if not IDENT.match(text):
        return 0, f"'{short(text)}' is not a valid name", NAME_RULE
    if len(text) > MAX_NAME_LENGTH:
        return (
            MAX_NAME_LENGTH,
            f"name '{text[:20]}...' is {len(text)} characters long",
            f"names have at most {MAX_NAME_LENGTH} characters",
        )
    if text in KEYWORDS:
        return (
            0,
            f"'{text}' is a Python keyword and cannot be a name",
            f"expressions are read with Python's syntax, where it is not a name: e.g. '{text}1'",
        )
    return None


def short(text: str, limit: int = 60) -> str:
    """`text` cut to `limit` characters, for a message that quotes what the user wrote."""
    return text if len(text) <= limit else text[: limit - 3] + "..."
