"""Limits on a scenario file, checked before it is parsed: a regular file, at most
:data:`MAX_SCENARIO_BYTES` bytes, UTF-8, nested at most :data:`MAX_NESTING` levels
(``/dev/zero`` or a key nested 1,000 deep is refused at once, not after the parser has
exhausted the memory or the stack)."""

from __future__ import annotations

import os
import stat
from pathlib import Path

from ridelab.errors import ScenarioError, excerpt

__all__ = [
    "MAX_NESTING",
    "MAX_SCENARIO_BYTES",
    "nesting_depth",
    "printable",
    "read_scenario_text",
]


def printable(text: str) -> str:
    """``text`` with every non-printable character escaped: one problem, one line.

    Parameters
    ----------
    text : str
        Any text.
    """
    return "".join(c if c.isprintable() else _escape(c) for c in text)


def _escape(char: str) -> str:
    code = ord(char)
    return f"\\u{code:04x}" if code <= 0xFFFF else f"\\U{code:08x}"


#: the largest scenario file read (bytes): a scenario is a page of settings
MAX_SCENARIO_BYTES = 1 << 20
#: the deepest nesting of tables, keys and arrays in a scenario file
MAX_NESTING = 24


def _skip_string(text: str, i: int) -> int:
    """The index just after the TOML string starting at ``text[i]`` (a quote)."""
    quote = text[i]
    if text.startswith(quote * 3, i):
        end = text.find(quote * 3, i + 3)
        if end < 0:
            return len(text)
        end += 3
        while end < len(text) and text[end] == quote:  # up to two more quotes belong to it
            end += 1
        return end
    j = i + 1
    while j < len(text) and text[j] not in (quote, "\n"):
        j += 2 if quote == '"' and text[j] == "\\" else 1
    return j + 1


def nesting_depth(text: str) -> int:
    """An upper bound of how deeply a TOML text nests, found without parsing it: table
    headers and dotted keys (``[a.b]``, ``a.b.c = 1``) count one level per part, arrays and
    inline tables one per bracket. Strings and comments are skipped.

    Parameters
    ----------
    text : str
        The TOML text.

    Returns
    -------
    int
        The deepest level (``a = 1``: 1, ``[t]`` then ``a = [[1]]``: 4).
    """
    deepest, base, i, n = 0, 0, 0, len(text)
    stack: list[str] = []  # the open brackets of the current value
    key_parts = 1  # parts of the key being read
    in_key, line_start = True, True
    while i < n:
        c = text[i]
        if c in "\"'":
            i = _skip_string(text, i)
            line_start = False
            continue
        if c == "#":
            end = text.find("\n", i)
            i = n if end < 0 else end
            continue
        if c == "\n":
            line_start = True
            if not stack:
                in_key, key_parts = True, 1
            i += 1
            continue
        if c in " \t\r":
            i += 1
            continue
        if line_start and not stack and c == "[":  # a table header: [a.b] or [[a.b]]
            j, parts = i, 1 + text.startswith("[[", i)  # an array of tables: one more
            while j < n and text[j] != "\n":
                if text[j] in "\"'":
                    j = _skip_string(text, j)
                    continue
                parts += text[j] == "."
                if text[j] == "#":
                    break
                j += 1
            base = parts
            deepest = max(deepest, base)
            i, line_start = j, False
            continue
        line_start = False
        if in_key:
            if c == ".":
                key_parts += 1
            elif c == "=":
                in_key = False
                deepest = max(deepest, base + key_parts + len(stack))
            i += 1
            continue
        if c in "[{":
            stack.append(c)
            deepest = max(deepest, base + key_parts + len(stack))
            if c == "{":
                in_key, key_parts = True, 1
        elif c in "]}" and stack:
            stack.pop()
        elif c == "," and stack and stack[-1] == "{":
            in_key, key_parts = True, 1
        i += 1
    return deepest


def read_scenario_text(path: str | Path) -> str:
    """The text of a scenario file: a regular file of at most :data:`MAX_SCENARIO_BYTES`,
    UTF-8, nested at most :data:`MAX_NESTING` levels, all checked before it is parsed.

    Parameters
    ----------
    path : str or Path
        The scenario file.

    Raises
    ------
    ScenarioError
        Naming the file (an excerpt of its name) and the limit it broke.
    """
    name = printable(excerpt(str(path)))
    try:
        with open(path, "rb") as fh:
            if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
                raise ScenarioError(
                    f"scenario file {name} is not a regular file (a device, pipe or folder): "
                    "give a TOML file"
                )
            raw = fh.read(MAX_SCENARIO_BYTES + 1)
    except FileNotFoundError:
        raise ScenarioError(f"scenario file {name} does not exist") from None
    except IsADirectoryError:
        raise ScenarioError(f"scenario file {name} is a folder: give a TOML file") from None
    except OSError as exc:
        raise ScenarioError(f"scenario file {name} cannot be read: {exc.strerror}") from None
    if len(raw) > MAX_SCENARIO_BYTES:
        raise ScenarioError(
            f"scenario file {name} is larger than {MAX_SCENARIO_BYTES:,} bytes: a scenario "
            "is a page of settings (sweep values belong in [sweep] lists)"
        )
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(
            f"scenario file {name} is not UTF-8 text (byte {exc.start}: {exc.reason})"
        ) from None
    depth = nesting_depth(text)
    if depth > MAX_NESTING:
        raise ScenarioError(
            f"scenario file {name} nests {depth} levels of tables, keys or arrays: at most "
            f"{MAX_NESTING} are allowed"
        )
    return text
