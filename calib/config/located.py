"""YAML with line numbers: every mapping and list remembers where its keys sit, so an
error can name the file, the line and the key."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from calib.errors import ConfigError

OFF = "off"  # the spelling of a switched-off model (rolling resistance, cohesion)

# --------------------------------------------------------------------------- YAML


class Located(dict):
    """A dict that remembers the source line of each key (``lines[key]``)."""

    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.lines: dict[str, int] = {}
        self.line: int | None = None


class LocatedList(list):
    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.lines: list[int] = []
        self.line: int | None = None


_MERGE = "tag:yaml.org,2002:merge"
# the tags plain YAML data resolves to: anything else (!!python/object, !custom) is code or
# an application's type, never a value calib reads
_PLAIN_TAGS = {
    f"tag:yaml.org,2002:{t}"
    for t in ("str", "int", "float", "bool", "null", "timestamp", "map", "seq", "merge")
}


#: values a YAML file may expand to: aliases of aliases multiply (ten of ten of ten... is
#: a file of a few lines that never finishes loading); the shipped files hold under 2000
MAX_YAML_VALUES = 200_000


@dataclass
class _Walk:
    """One file's conversion: values made so far, and the collections being made (an
    alias inside its own anchor, &a [*a], would recurse for ever)."""

    file: str
    made: int = 0
    open: set[int] = field(default_factory=set)


def _convert(node: yaml.Node, file: str | _Walk) -> Any:
    walk = file if isinstance(file, _Walk) else _Walk(file)
    if id(node) in walk.open:
        raise ConfigError(
            "an alias inside its own anchor (&a [*a]): write the value out",
            walk.file,
            node.start_mark.line + 1,
        )
    walk.made += 1
    if walk.made > MAX_YAML_VALUES:
        raise ConfigError(  # no line: where the count runs out is not where the aliases multiply
            f"the file expands to more than {MAX_YAML_VALUES} values (aliases of aliases?): write "
            "the values out",
            walk.file,
        )
    if isinstance(node, yaml.CollectionNode):
        walk.open.add(id(node))
        try:
            return _convert_node(node, walk)
        finally:
            walk.open.discard(id(node))
    return _convert_node(node, walk)


def _convert_node(node: yaml.Node, walk: _Walk) -> Any:
    file = walk.file
    if node.tag not in _PLAIN_TAGS:
        raise ConfigError(
            f"YAML tag {node.tag!r} is not supported: write the value out plainly",
            file,
            node.start_mark.line + 1,
        )
    if isinstance(node, yaml.MappingNode):
        out = Located()
        out.line = node.start_mark.line + 1
        merged: list[yaml.Node] = []
        for knode, vnode in node.value:
            if knode.tag == _MERGE:  # '<<: *anchor': the anchor's keys, unless given here
                merged.extend(vnode.value if isinstance(vnode, yaml.SequenceNode) else [vnode])
                continue
            key = _convert(knode, walk)
            if not isinstance(key, (str, int, float)):
                raise ConfigError("mapping keys must be plain names", file, knode.start_mark.line + 1)
            key = str(key)
            if key in out:
                raise ConfigError("duplicate key", file, knode.start_mark.line + 1, key)
            out[key] = _convert(vnode, walk)
            out.lines[key] = knode.start_mark.line + 1
        for mnode in merged:
            base = _convert(mnode, walk)
            if not isinstance(base, Located):
                raise ConfigError(
                    "'<<' merges a mapping (an anchored one, &name)", file, mnode.start_mark.line + 1
                )
            for key, value in base.items():
                if key not in out:
                    out[key], out.lines[key] = value, base.lines[key]
        return out
    if isinstance(node, yaml.SequenceNode):
        out = LocatedList()
        out.line = node.start_mark.line + 1
        for v in node.value:
            out.append(_convert(v, walk))
            out.lines.append(v.start_mark.line + 1)
        return out
    # scalars: let PyYAML's resolver type them, but keep 'off'/'no' as the string 'off'
    # (YAML 1.1 reads them as False, which would be a confusing number for a model switch)
    if isinstance(node, yaml.ScalarNode) and node.tag == "tag:yaml.org,2002:bool":
        if node.value.lower() in ("off", "no"):
            return OFF
    if isinstance(node, yaml.ScalarNode) and node.style is None:
        if problem := _yaml11_number(node.value):
            raise ConfigError(problem, file, node.start_mark.line + 1)
    try:
        return _scalar(node)
    except (yaml.YAMLError, ValueError) as exc:  # a tag on a value it cannot hold (!!int abc)
        raise ConfigError(
            f"not valid YAML: {getattr(exc, 'problem', None) or exc}", file, node.start_mark.line + 1
        ) from None


def _yaml11_number(text: str) -> str | None:
    """What YAML 1.1 would silently make of a plain number written with a leading zero
    (0600 is octal, 384) or with colons (1:30 is base 60, 90), said as an error."""
    if re.fullmatch(r"[-+]?0[0-9_]+", text):
        plain = text.replace("_", "").lstrip("+")
        sign = "-" if plain.startswith("-") else ""
        digits = plain.lstrip("-").lstrip("0") or "0"
        return f"{text}: YAML reads a number with a leading 0 as octal (0600 is 384): write {sign}{digits}"
    if re.fullmatch(r"[-+]?[0-9][0-9_]*(:[0-5]?[0-9])+(\.[0-9_]*)?", text):
        return f"{text}: YAML reads numbers with colons in base 60 (1:30 is 90): write the number itself"
    return None


def _scalar(node: yaml.ScalarNode) -> Any:
    loader = yaml.SafeLoader("")
    try:
        value = loader.construct_object(node, deep=True)
    finally:
        loader.dispose()
    # PyYAML reads 1e6 (no dot) as a string; engineers write it all the time
    if isinstance(value, str) and node.style is None:
        try:
            return float(value)
        except ValueError:
            return value
    return value


def read_text_file(path: str | Path) -> str:
    """A user's text file as UTF-8 (a BOM is dropped). Raises ConfigError naming the file
    (and the line of a byte that is not UTF-8) for a missing file, a folder, or other text."""
    path = Path(path)
    if path.is_dir():
        raise ConfigError("is a folder, not a file (give the file's path)", path)
    if not path.is_file():
        raise ConfigError("file not found (check the path)", path)
    raw = path.read_bytes()
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise ConfigError(
            f"not UTF-8 text (byte 0x{raw[exc.start]:02x}); save the file as UTF-8", path, line
        ) from None


def load_yaml(path: str | Path) -> Located:
    """Read a YAML mapping, keeping line numbers. Raises ConfigError naming the file."""
    text = read_text_file(path)
    try:  # PyYAML's composer and _convert both recurse once per level
        return _load(text, path)
    except RecursionError:
        raise ConfigError(
            "nested deeper than calib reads (hundreds of [ or { inside each other)", path
        ) from None


def _load(text: str, path: str | Path) -> Located:
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark else None
        problem = getattr(exc, "problem", exc)
        if isinstance(exc, yaml.reader.ReaderError):  # a NUL or control byte: its place, no mark
            line = text.count("\n", 0, exc.position) + 1
            problem = f"a control character (0x{exc.character:02x}) that YAML does not allow; remove it"
        raise ConfigError(f"not valid YAML: {problem}", path, line) from None
    if node is None or not isinstance(node, yaml.MappingNode):
        raise ConfigError("expected a mapping of keys at the top level", path, 1)
    return _convert(node, str(path))


def key_line(path: str | Path | None, dotted: str) -> int | None:
    """The line of ``dotted`` (``bin.box_height_m``) in the YAML file ``path``, or of the
    nearest section of it the file has (a key left at its default has none of its own);
    None when the file cannot be read or has neither. For the checks made after loading
    (geometry, time step), which know the key but no longer the file's lines."""
    if path is None:
        return None
    try:
        node: Any = load_yaml(path)
    except (ConfigError, OSError):
        return None
    line = None
    for part in dotted.split("."):
        if not isinstance(node, Located) or part not in node:
            break
        line, node = node.lines[part], node[part]
    return line
