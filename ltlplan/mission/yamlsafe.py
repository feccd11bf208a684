"""YAML reading for mission files: safe loader only, with the position of every value.

The file is composed into PyYAML's node graph with :class:`yaml.SafeLoader` (no object is
constructed from a tag), then walked once to build plain Python data (dict, list, str, int,
float, bool, None) together with the ``(line, column)`` of every key path.  The walk refuses:

* files over :data:`MAX_BYTES` bytes, files that are not UTF-8, empty files, anything that is
  not a regular file (FIFOs, devices such as ``/dev/zero``, directories: :func:`read_text_file`);
* explicit tags other than the plain YAML types (``!!python/object...`` and friends);
* duplicate keys, merge keys (``<<``), non-scalar keys;
* more than :data:`MAX_NODES` nodes after alias expansion (alias bombs), recursive aliases;
* NaN and infinite numbers (``.nan``, ``.inf``).

Mapping keys are always taken as text (``on: 1`` has the key ``"on"``, not ``True``).

Key paths are dotted for mappings and bracketed for sequences: ``predicates.p1.epsilon``,
``system.f[1]``, ``trajectories.z1.H[0][1]``.  Lines and columns are 1-based.

Examples
--------
>>> doc = load_yaml_text("a:\\n  b: [1, 2.5]\\n")
>>> doc.data
{'a': {'b': [1, 2.5]}}
>>> doc.locations["a.b[1]"]
(2, 10)
"""

from __future__ import annotations

import math
import os
import stat
from dataclasses import dataclass, field
from typing import Any

import yaml

from ..errors import MissionError

__all__ = ["MAX_BYTES", "MAX_NODES", "Document", "load_yaml_file", "load_yaml_text", "read_text_file",
           "child_path"]

#: largest accepted mission file, in bytes
MAX_BYTES = 1_000_000
#: most nodes a document may have once aliases are expanded
MAX_NODES = 100_000

_STD = "tag:yaml.org,2002:"
_SCALAR_TAGS = {_STD + t for t in ("str", "int", "float", "bool", "null")}


def child_path(parent: str, key: str | int) -> str:
    """The key path of a child: ``child_path("a", "b") == "a.b"``, ``child_path("a", 0) == "a[0]"``."""
    if isinstance(key, int):
        return f"{parent}[{key}]"
    return f"{parent}.{key}" if parent else str(key)


@dataclass
class Document:
    """A parsed YAML file.

    Attributes
    ----------
    data : dict
        The top-level mapping as plain Python data.
    locations : dict str -> (int, int)
        1-based (line, column) of the value at each key path (``""`` is the top level).
    key_locations : dict str -> (int, int)
        1-based (line, column) of the key itself, for mapping entries.
    nodes : dict str -> yaml.Node
        The scalar node at each key path (to map a position inside a string into the file).
    text : str
        The file's text.
    path : str or None
        The file name, for messages.
    overridden : dict str -> (str, str, object)
        Key paths replaced by overrides (``--set``, ``--seed``): where the override came from,
        the key as written and the value, so that an error names the override.
    """

    data: Any
    locations: dict[str, tuple[int, int]] = field(default_factory=dict)
    key_locations: dict[str, tuple[int, int]] = field(default_factory=dict)
    nodes: dict[str, Any] = field(default_factory=dict)
    text: str = ""
    path: str | None = None
    overridden: dict[str, tuple[str, str, Any]] = field(default_factory=dict)

    def where(self, key: str) -> tuple[int | None, int | None]:
        """(line, column) of ``key``, or of its nearest ancestor that has one."""
        k = key
        while True:
            if k in self.locations:
                return self.locations[k]
            if not k:
                return (None, None)
            k = _parent(k)

    def position_in_string(self, key: str, offset: int) -> tuple[int | None, int | None]:
        """(line, column) in the file of character ``offset`` (0-based) of the string at ``key``.

        Exact for plain, quoted and block scalars without escapes; for escape sequences it
        stays close.  Falls back to the start of the value.
        """
        node = self.nodes.get(key)
        if node is None or not isinstance(node, yaml.ScalarNode):
            return self.where(key)
        value = node.value
        text = self.text
        start, end = node.start_mark.index, node.end_mark.index
        if node.style in ("'", '"'):
            start += 1
        elif node.style in ("|", ">"):
            nl = text.find("\n", start, end)
            start = nl + 1 if nl >= 0 else start
        offset = max(0, min(offset, len(value)))
        p = start
        for i in range(offset + 1):
            if i == len(value):  # just past the end of the value
                break
            ch = value[i]
            while p < end and text[p] != ch:
                p += 1
            if p >= end:
                return self.where(key)
            if i < offset:
                p += 1
        line = text.count("\n", 0, p) + 1
        column = p - (text.rfind("\n", 0, p) + 1) + 1
        return (line, column)


def _parent(key: str) -> str:
    if key.endswith("]"):
        return key[: key.rindex("[")]
    if "." in key:
        return key[: key.rindex(".")]
    return ""


def _error(msg: str, path: str | None, mark=None, *, key: str | None = None, hint: str | None = None,
           line: int | None = None, column: int | None = None) -> MissionError:
    if mark is not None:
        line, column = mark.line + 1, mark.column + 1
    return MissionError(msg, path=path, key=key or None, line=line, column=column, hint=hint)


def read_text_file(path: str | os.PathLike, *, max_bytes: int = MAX_BYTES,
                   what: str = "mission file") -> str:
    """The text of a regular file of at most ``max_bytes`` bytes (UTF-8, a BOM dropped).

    Every file ltlplan reads from a user (missions, campaigns, HOA automata, ``runs.csv``) goes
    through here, so that no input is unbounded: a FIFO, a device (``/dev/zero``), a directory
    or a socket is refused before it is opened (opening a FIFO would block, reading
    ``/dev/zero`` would never end), and at most ``max_bytes + 1`` bytes are ever read.

    Parameters
    ----------
    path : path-like
    max_bytes : int
        The limit (:data:`MAX_BYTES` for missions and campaigns).
    what : str
        What the file is, for the message ("mission file", "HOA file", ...).

    Raises
    ------
    MissionError
        Not a regular file, unreadable, too large, or not UTF-8 (with the line and column of
        the first bad byte).

    Examples
    --------
    >>> try:
    ...     read_text_file("/dev/zero")
    ... except MissionError as exc:
    ...     print(exc.reason)
    cannot read the mission file: it is not a regular file (a character device)
    """
    name = os.fspath(path)
    try:
        st = os.stat(name)
    except OSError as exc:
        raise _error(f"cannot read the {what}: {exc.strerror or exc}", name) from None
    if not stat.S_ISREG(st.st_mode):
        raise _error(f"cannot read the {what}: it is not a regular file ({_kind_of(st.st_mode)})", name,
                     hint="give the path of an ordinary file")
    if st.st_size > max_bytes:
        raise _error(f"{what} too large ({st.st_size} bytes; the limit is {max_bytes} bytes)", name)
    try:
        with open(name, "rb") as fh:
            raw = fh.read(max_bytes + 1)
    except OSError as exc:
        raise _error(f"cannot read the {what}: {exc.strerror or exc}", name) from None
    if len(raw) > max_bytes:
        raise _error(f"{what} too large (more than {max_bytes} bytes)", name)
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        before = raw[: exc.start]
        line = before.count(b"\n") + 1
        column = exc.start - (before.rfind(b"\n") + 1) + 1
        raise _error(f"the {what} is not valid UTF-8 text", name, line=line, column=column) from None


def _kind_of(mode: int) -> str:
    for test, kind in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return kind
    return "not a plain file"  # pragma: no cover


def load_yaml_file(path: str | os.PathLike, *, max_bytes: int = MAX_BYTES) -> Document:
    """Read and parse a mission file (see the module docstring for what is refused).

    Raises
    ------
    MissionError
        With the file name, line and column.
    """
    name = os.fspath(path)
    text = read_text_file(name, max_bytes=max_bytes)
    return load_yaml_text(text, path=name, max_bytes=max_bytes)


def load_yaml_text(text: str, *, path: str | None = None, max_bytes: int = MAX_BYTES,
                   max_nodes: int = MAX_NODES) -> Document:
    """Parse YAML text into a :class:`Document` (top level must be a mapping).

    Raises
    ------
    MissionError
        With line and column.
    """
    if len(text.encode("utf-8")) > max_bytes:
        raise _error(f"file too large (more than {max_bytes} bytes)", path)
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or exc.context or "invalid YAML"
        if exc.context and exc.problem:
            problem = (f"{exc.context}, {exc.problem}" if exc.problem.startswith("but")
                       else f"{exc.problem} ({exc.context})")
        raise _error(f"YAML syntax error: {problem}", path, mark) from None
    except yaml.YAMLError as exc:  # pragma: no cover - unmarked reader errors
        raise _error(f"YAML error: {exc}", path) from None
    if root is None:
        raise _error("the mission file is empty (expected a mapping with system, initial_state, "
                     "predicates, specification, ...)", path, line=1, column=1)
    if not isinstance(root, yaml.MappingNode):
        kind = "a list" if isinstance(root, yaml.SequenceNode) else "a single value"
        raise _error(f"the top level of a mission file must be a mapping (key: value), found {kind}",
                     path, root.start_mark)
    doc = Document(data=None, text=text, path=path)
    doc.data = _Walker(doc, max_nodes).walk(root)
    return doc


class _Walker:
    def __init__(self, doc: Document, max_nodes: int) -> None:
        self.doc = doc
        self.max_nodes = max_nodes
        self.count = 0
        self.constructor = yaml.constructor.SafeConstructor()

    def fail(self, msg: str, node, key: str, hint: str | None = None) -> MissionError:
        return _error(msg, self.doc.path, node.start_mark, key=key, hint=hint)

    def walk(self, root) -> Any:
        # iterative depth-first walk: (node, key path, container, slot, ancestors)
        result: dict = {}
        stack: list = [(root, "", None, None, frozenset())]
        first = True
        while stack:
            node, key, container, slot, ancestors = stack.pop()
            self.count += 1
            if self.count > self.max_nodes:
                raise self.fail(f"too many YAML nodes (more than {self.max_nodes} after expanding aliases); "
                                "is this an alias bomb?", node, key)
            if id(node) in ancestors:
                raise self.fail("recursive alias: a node contains itself", node, key)
            self.doc.locations[key] = (node.start_mark.line + 1, node.start_mark.column + 1)
            if isinstance(node, yaml.ScalarNode):
                value = self.scalar(node, key)
                self.doc.nodes[key] = node
            elif isinstance(node, yaml.SequenceNode):
                self.check_tag(node, _STD + "seq", key)
                value = [None] * len(node.value)
                inner = ancestors | {id(node)}
                for i in reversed(range(len(node.value))):
                    stack.append((node.value[i], child_path(key, i), value, i, inner))
            elif isinstance(node, yaml.MappingNode):
                self.check_tag(node, _STD + "map", key)
                value = {} if not first else result
                inner = ancestors | {id(node)}
                seen: dict[str, Any] = {}
                entries = []
                for knode, vnode in node.value:
                    if not isinstance(knode, yaml.ScalarNode):
                        raise self.fail("mapping keys must be plain names, not lists or mappings", knode, key)
                    if knode.tag == _STD + "merge":
                        raise self.fail("merge keys (<<) are not supported; write the keys out", knode, key)
                    if knode.tag not in _SCALAR_TAGS and knode.tag != _STD + "timestamp":
                        raise self.fail(f"YAML tag {_short(knode.tag)} is not allowed "
                                        "(mission files use plain YAML only)", knode, key)
                    k = knode.value
                    if k in seen:
                        line = seen[k].start_mark.line + 1
                        raise self.fail(f"duplicate key `{k}` (first defined on line {line})", knode,
                                        child_path(key, k))
                    seen[k] = knode
                    sub = child_path(key, k)
                    self.doc.key_locations[sub] = (knode.start_mark.line + 1, knode.start_mark.column + 1)
                    value[k] = None
                    entries.append((vnode, sub, value, k, inner))
                stack.extend(reversed(entries))
            else:  # pragma: no cover
                raise self.fail("unsupported YAML node", node, key)
            first = False
            if container is not None:
                container[slot] = value
        return result

    def check_tag(self, node, expected: str, key: str) -> None:
        if node.tag != expected:
            raise self.fail(f"YAML tag {_short(node.tag)} is not allowed (mission files use plain YAML only)",
                            node, key)

    def scalar(self, node, key: str) -> Any:
        tag = node.tag
        if tag == _STD + "str" or tag == _STD + "timestamp" and node.style is None:
            return node.value
        if tag in _SCALAR_TAGS:
            try:
                value = self.constructor.construct_object(node)
            except yaml.YAMLError as exc:
                raise self.fail(f"invalid value: {exc}", node, key) from None
            if isinstance(value, float) and not math.isfinite(value):
                raise self.fail(f"`{node.value}` is not a finite number (NaN and infinity are not allowed)",
                                node, key)
            return value
        hint = None
        if not tag.startswith("tag:") and node.style is None:
            hint = (f"YAML reads a leading `!` as a tag: to write the formula or text `{tag} {node.value}`"
                    f"".rstrip() + ", put it in quotes")
        raise self.fail(f"YAML tag {_short(tag)} is not allowed (mission files use plain YAML only; "
                        "nothing is ever constructed from a tag)", node, key, hint=hint)


def _short(tag: str) -> str:
    return "!!" + tag[len(_STD):] if tag.startswith(_STD) else tag
