"""YAML reading that keeps the line of every key and value.

The text is composed into a node tree with a safe loader, so every field path can be
mapped to the 1-based line of its node, then constructed into plain Python data.
The loader reads ``3e-6`` as a float (YAML 1.2; PyYAML's YAML 1.1 rules need ``3.0e-6``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

import yaml

_FLOAT_12 = re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$")

Path_ = tuple[str | int, ...]
# Most YAML nodes a document may expand to, aliases expanded: the shipped scenario and sweep
# files have at most 124 (the parameter files a few thousand), a sweep listing 10 000 runs of two values each about 50 000; every
# node costs a line-map entry and a pass of validation (an alias bomb of 9 levels of 9
# aliases would be 5e7 nodes and 6 GB).
MAX_NODES = 200_000


class ScenarioLoader(yaml.SafeLoader):
    """Safe loader that also reads exponent floats without a dot (``3e-6``)."""


ScenarioLoader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_12, list("-+0123456789"))


class DocumentError(Exception):
    """A document that parses as YAML but cannot be used; ``path`` and ``line`` say where."""

    def __init__(self, path: Path_, line: int | None, message: str) -> None:
        self.path, self.line = path, line
        super().__init__(message)


class DuplicateKey(DocumentError):
    """A mapping that gives the same key twice."""

    def __init__(self, path: Path_, key: str, line: int, first_line: int) -> None:
        self.key, self.first_line = key, first_line
        super().__init__((*path, key), line,
                         f"duplicate key {key!r} (first given on line {first_line})")


class TooLarge(DocumentError):
    """A document whose aliases expand it past :data:`MAX_NODES` nodes (an alias bomb)."""


@dataclass
class LineMap:
    """1-based lines of the nodes of a YAML document, by field path."""

    values: dict[Path_, int] = field(default_factory=dict)
    keys: dict[Path_, int] = field(default_factory=dict)

    def value_line(self, path: Path_) -> int | None:
        """Line of the value at ``path``, or of its nearest ancestor given in the file."""
        for end in range(len(path), -1, -1):
            if path[:end] in self.values:
                return self.values[path[:end]]
        return None

    def key_line(self, path: Path_) -> int | None:
        """Line of the key naming ``path`` (its value's line if it is a list item)."""
        return self.keys.get(path, self.value_line(path))


def _expanded_size(root: yaml.Node) -> tuple[int, yaml.Node | None]:
    """Nodes of the document with every alias expanded, counted without expanding them,
    and the most repeated node reached through an alias (None without aliases).

    Raises
    ------
    TooLarge
        A node that holds itself through an alias (its expansion has no end).
    """
    sizes: dict[int, int] = {}
    uses: dict[int, int] = {}
    order: list[yaml.Node] = []
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:  # post-order, each distinct node once (no recursion: depth is the file's)
        node, children_done = stack.pop()
        if children_done:
            if any(id(c) not in sizes for c in _children(node)):  # on its own path
                raise TooLarge((), node.start_mark.line + 1,
                               "a node holds itself through an alias (its expansion has no end)")
            sizes[id(node)] = 1 + sum(sizes[id(c)] for c in _children(node))
            continue
        uses[id(node)] = uses.get(id(node), 0) + 1
        if uses[id(node)] > 1:
            continue
        order.append(node)
        stack.append((node, True))
        stack.extend((c, False) for c in _children(node))
    repeated = max(order, key=lambda n: (uses[id(n)] > 1) * sizes[id(n)] * uses[id(n)])
    return sizes[id(root)], repeated if uses[id(repeated)] > 1 else None


def check_size(root: yaml.Node) -> None:
    """Refuse a composed document that expands past ``MAX_NODES`` nodes (or without end).

    Raises
    ------
    TooLarge
        With the line of the node most repeated through aliases.
    """
    if root is None:  # an empty document
        return
    size, repeated = _expanded_size(root)
    if size > MAX_NODES:
        anchor = "" if repeated is None else (
            f"; the node on line {repeated.start_mark.line + 1} is repeated through aliases")
        raise TooLarge((), None if repeated is None else repeated.start_mark.line + 1,
                       f"the document expands to {size} YAML nodes, more than the"
                       f" {MAX_NODES} a scenario, sweep or parameter file may have{anchor}")


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.MappingNode):
        return [item for pair in node.value for item in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def _walk(node: yaml.Node, path: Path_, lines: LineMap) -> None:
    lines.values[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        seen: dict[Any, int] = {}
        for key_node, value_node in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else None
            if key is None or key == "<<":
                continue
            line = key_node.start_mark.line + 1
            if key in seen:
                raise DuplicateKey(path, key, line, seen[key])
            seen[key] = line
            lines.keys[(*path, key)] = line
            _walk(value_node, (*path, key), lines)
    elif isinstance(node, yaml.SequenceNode):
        for index, item in enumerate(node.value):
            _walk(item, (*path, index), lines)


def parse(text: str) -> tuple[Any, LineMap | None]:
    """Parse YAML text into data and the line map of its nodes.

    Parameters
    ----------
    text : str
        One YAML document.

    Returns
    -------
    data : Any
        The constructed document (None for an empty one).
    lines : LineMap or None
        Lines by field path (None for an empty document).

    Raises
    ------
    yaml.YAMLError
        Malformed YAML.
    DuplicateKey
        A mapping gives a key twice.
    TooLarge
        The document expands to more than ``MAX_NODES`` nodes through its aliases, or
        without end (a node that holds itself).
    """
    loader = ScenarioLoader(text)
    try:
        root = loader.get_single_node()
        if root is None:
            return None, None
        check_size(root)
        lines = LineMap()
        _walk(root, (), lines)
        return loader.construct_document(root), lines
    finally:
        loader.dispose()
