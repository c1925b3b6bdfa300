"""Read cargoride's docstrings as the code writes them, before numpydoc renders them.

Two habits of the codebase that reStructuredText reads otherwise:

- parameters are written ``name : description [unit]`` (the style guide's one-line form), where
  numpydoc expects ``name : type``; a description there is moved to the next line;
- ``|x|`` means an absolute value, where reStructuredText sees a substitution; a bar outside an
  inline literal is escaped;
- a bullet list may follow its paragraph's last line directly, as in Markdown; a blank line is
  put before it.
"""

from __future__ import annotations

import re
from typing import Any

from sphinx.application import Sphinx

_SECTIONS = {"Parameters", "Other Parameters", "Attributes"}
_ENTRY = re.compile(r"^(?P<indent>\s*)(?P<names>\*{0,2}[A-Za-z_][\w, *]*?) : (?P<rest>.+)$")
_TYPE = re.compile(
    r"[A-Za-z_][\w.]*(\[[^\]]*\])?(( or |, | \| )[A-Za-z_][\w.]*(\[[^\]]*\])?)*(, optional)?"
)
_LITERAL = re.compile(r"(``.+?``)")


def _escape_bars(line: str) -> str:
    if line.lstrip().startswith("| ") or "|" not in line:
        return line
    parts = _LITERAL.split(line)
    return "".join(p if p.startswith("``") else re.sub(r"(?<!\\)\|", r"\\|", p) for p in parts)


def _split_descriptions(lines: list[str]) -> list[str]:
    out: list[str] = []
    section = ""
    for i, line in enumerate(lines):
        following = lines[i + 1] if i + 1 < len(lines) else ""
        if following.strip() and set(following.strip()) == {"-"}:
            section = line.strip()
        match = _ENTRY.match(line)
        if section in _SECTIONS and match and not _TYPE.fullmatch(match["rest"].strip()):
            indent = match["indent"]
            out.append(f"{indent}{match['names']}")
            out.append(f"{indent}    {match['rest']}")
            continue
        out.append(line)
    return out


def _separate_lists(lines: list[str]) -> list[str]:
    out: list[str] = []
    for line in lines:
        previous = out[-1] if out else ""
        starts_list = line.lstrip().startswith("- ")
        if starts_list and previous.strip() and not previous.lstrip().startswith("- "):
            if len(previous) - len(previous.lstrip()) <= len(line) - len(line.lstrip()):
                if not previous.startswith(" " * (len(line) - len(line.lstrip()) + 1)):
                    out.append("")
        out.append(line)
    return out


def process(app: Sphinx, what: str, name: str, obj: Any, options: Any, lines: list[str]) -> None:
    """``autodoc-process-docstring`` handler: rewrite ``lines`` in place."""
    lines[:] = [_escape_bars(line) for line in _separate_lists(_split_descriptions(lines))]


def setup(app: Sphinx) -> dict[str, Any]:
    app.setup_extension("sphinx.ext.autodoc")
    app.connect("autodoc-process-docstring", process, priority=100)
    return {"parallel_read_safe": True}
