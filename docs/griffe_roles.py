"""A Griffe extension for the API reference: the docstrings' Sphinx roles as cross-references.

The docstrings are written for both readers, an editor and this site, in reStructuredText's
inline forms: ``:class:`~rbt_arena.rules.game.Game``` and double backquotes. mkdocstrings reads
Markdown, so this extension rewrites each role as an autorefs link (``[`Game`][rbt_arena.rules.game.Game]``)
when its target is a public object of the three packages, resolved from the docstring's own scope
as Python would (``:meth:`Engine.q_rows``` inside ``engine``), and as code otherwise (numpy's,
or a private helper's); double backquotes become single ones, and doctest blocks (``>>>`` lines
and what they print, up to a blank line) fenced Python console blocks.
"""

from __future__ import annotations

import re
from typing import Any

import griffe

PACKAGES = ("rbt_arena", "bots", "tournaments")
ROLE = re.compile(r":(?:py:)?(?:class|func|meth|mod|attr|data|exc|obj|const):`(~?)([\w.]+)(\(\))?`")


def _target(obj: griffe.Object, name: str) -> str | None:
    """The full path of ``name`` as seen from ``obj``'s scope, if it is a public object of ours."""
    head, _, rest = name.partition(".")
    candidates = [name]
    try:
        resolved = obj.resolve(head)
        candidates.insert(0, f"{resolved}.{rest}" if rest else resolved)
    except (griffe.NameResolutionError, AttributeError):
        pass
    for path in candidates:
        if path.split(".")[0] not in PACKAGES or any(p.startswith("_") for p in path.split(".")):
            continue
        try:
            found = obj.modules_collection[path]
        except (KeyError, griffe.AliasResolutionError):
            continue
        return str(getattr(found, "path", path))
    return None


def rewrite(obj: griffe.Object, text: str) -> str:
    """``text`` with its roles as links or code, and double backquotes as single ones."""

    def role(match: re.Match[str]) -> str:
        short, name, call = match.group(1), match.group(2), match.group(3) or ""
        shown = (name.rsplit(".", 1)[-1] if short else name) + call
        path = _target(obj, name)
        return f"[`{shown}`][{path}]" if path else f"`{shown}`"

    out = []
    for chunk in _fenced(text.split("\n")):
        fenced = chunk.lstrip().startswith("```pycon")
        out.append(chunk if fenced else re.sub(r"``([^`]+?)``", r"`\1`", ROLE.sub(role, chunk)))
    return "\n".join(out)


def _fenced(lines: list[str]) -> list[str]:
    """The docstring's lines as chunks: each doctest block one fenced chunk, every other line its own."""
    chunks: list[str] = []
    block: list[str] = []
    for line in lines + [""]:
        if block and line.strip():
            block.append(line)
            continue
        if block:  # fenced at the margin: an indented fence would be an indented code block's text
            indent = len(block[0]) - len(block[0].lstrip())
            chunks.append("\n".join(["```pycon", *(b[indent:] for b in block), "```"]))
            block = []
        if line.lstrip().startswith(">>> "):
            block = [line]
        else:
            chunks.append(line)
    return chunks[:-1]


def _walk(obj: griffe.Object) -> Any:
    yield obj
    for member in obj.members.values():
        if not member.is_alias:
            yield from _walk(member)  # type: ignore[arg-type]


class SphinxRoles(griffe.Extension):
    """Rewrites every docstring of a package once it is loaded (its names all resolvable)."""

    def on_package(self, *, pkg: griffe.Module, **kwargs: Any) -> None:
        for obj in _walk(pkg):
            if obj.docstring is not None:
                obj.docstring.value = rewrite(obj, obj.docstring.value)
