"""Study files: YAML with line numbers, ``--set`` overrides, validation with located errors.

The YAML is composed into nodes (each with its start mark) and constructed by hand, so
every value's location ``(key, key, index, ...)`` maps to ``line:column`` in the file.
A pydantic error's ``loc`` is mapped back to the nearest YAML node and reported as
``FILE:LINE:COL: field.path: message``; a value that came from ``--set key=value`` is
reported as ``--set key=value: field.path: message``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from .registry import get_study_class, study_kinds

MAX_FILE_BYTES = 5_000_000
MAX_YAML_NODES = 200_000  # values constructed per document, aliases counted once per use ("billion laughs")


# ----------------------------------------------------------------------------- YAML 1.2 scalars
#
# PyYAML resolves plain scalars by the YAML 1.1 rules (-010 octal, 1:30 sexagesimal, yes/on
# booleans, 1.0e6 a string). krit uses the YAML 1.2 core schema, as a JSON-Schema-aware
# editor does, and refuses the plain scalars that the two versions read differently.

_YAML11_ONLY = "tag:krit:yaml-1.1-only"
_RE_12_INT = r"[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+"
_RE_12_FLOAT = r"[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN)"
_RE_11_ONLY = (
    r"yes|Yes|YES|no|No|NO|on|On|ON|off|Off|OFF"  # 1.1 booleans
    r"|[-+]?0[0-9_]+"  # 1.1 octal (1.2: decimal)
    r"|[-+]?0b[01_]+"  # 1.1 binary
    r"|[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+(?:\.[0-9_]*)?"  # 1.1 sexagesimal
    r"|[-+]?0x[0-9a-fA-F_]*_[0-9a-fA-F_]*"  # 1.1 hex with underscores
    r"|[-+]?(?:[0-9][0-9_]*)?_[0-9_]*(?:\.[0-9_]*)?(?:[eE][-+][0-9]+)?"  # 1.1 numbers with underscores
    r"|[-+]?[0-9][0-9_]*\.[0-9_]*_[0-9_]*(?:[eE][-+][0-9]+)?"
)


class Yaml12Loader(yaml.SafeLoader):
    """SafeLoader with the YAML 1.2 core schema for plain scalars (see above)."""


def _yaml12_resolvers():
    import re

    keep = {"tag:yaml.org,2002:null", "tag:yaml.org,2002:merge"}
    table: dict = {}
    for first, entries in yaml.SafeLoader.yaml_implicit_resolvers.items():
        table[first] = [(tag, rx) for tag, rx in entries if tag in keep]
    Yaml12Loader.yaml_implicit_resolvers = table
    rules = [
        (_YAML11_ONLY, _RE_11_ONLY),
        ("tag:yaml.org,2002:bool", r"true|True|TRUE|false|False|FALSE"),
        ("tag:yaml.org,2002:int", _RE_12_INT),
        ("tag:yaml.org,2002:float", _RE_12_FLOAT),
    ]
    firsts = list("-+0123456789.yYnNoOtTfF")
    for tag, rx in rules:
        Yaml12Loader.add_implicit_resolver(tag, re.compile(rf"^(?:{rx})$"), firsts)


def _construct_int(loader, node):
    return int(loader.construct_scalar(node), 0)


def _construct_float(loader, node):
    text = loader.construct_scalar(node).lower()
    if text.endswith(".inf"):
        return float("-inf") if text.startswith("-") else float("inf")
    if text == ".nan":
        return float("nan")
    return float(text)


def _construct_bool(loader, node):
    return loader.construct_scalar(node).lower() == "true"


_yaml12_resolvers()
Yaml12Loader.add_constructor("tag:yaml.org,2002:int", _construct_int)
Yaml12Loader.add_constructor("tag:yaml.org,2002:float", _construct_float)
Yaml12Loader.add_constructor("tag:yaml.org,2002:bool", _construct_bool)
Yaml12Loader.add_constructor(_YAML11_ONLY, lambda loader, node: loader.construct_scalar(node))


def yaml11_difference(text: str) -> str:
    """Why the plain scalar ``text`` (a YAML-1.1-only form) is refused, with what to write."""
    import re

    t = text.replace("_", "")
    if text.lower() in ("yes", "on", "no", "off"):
        v11 = "true" if text.lower() in ("yes", "on") else "false"
        return (f"'{text}' is read differently by YAML readers: YAML 1.1 reads it as {v11}, YAML 1.2 as the string "
                f"'{text}'; write {v11} for the boolean, or quote it for a string")
    if ":" in text:
        sign = -1 if t.startswith("-") else 1
        parts = t.lstrip("+-").split(":")
        v = 0.0 if "." in parts[-1] else 0
        for part in parts:
            v = v * 60 + (float(part) if "." in part else int(part))
        return (f"'{text}' is read differently by YAML readers: YAML 1.1 reads it as the sexagesimal number "
                f"{sign * v}, YAML 1.2 as a string; quote it for a string or write the number")
    body = t.lstrip("+-")
    sign = "-" if t.startswith("-") else ""
    if re.fullmatch(r"0[0-9]+", body):
        try:
            v11 = f"the octal number {sign}{int(body, 8)}"
        except ValueError:
            v11 = "an invalid octal number"
        return (f"'{text}' is read differently by YAML readers: YAML 1.1 reads it as {v11}, YAML 1.2 as the "
                f"decimal {sign}{int(body)}; write it without leading zeros (or 0o... for octal)")
    try:
        v = int(t, 0) if not any(c in t for c in ".eE") or t.lower().startswith(("0x", "-0x", "+0x")) else float(t)
    except ValueError:
        v = None
    what = f"the number {v}" if v is not None else "a number"
    return (f"'{text}' is read differently by YAML readers: YAML 1.1 reads it as {what}, YAML 1.2 as a string; "
            f"write the number without '_' / '0b' (or quote it for a string)")


class StudyError(Exception):
    """Invalid input (exit status 2). ``messages``: one located line per problem."""

    def __init__(self, messages: list[str]):
        self.messages = list(messages)
        super().__init__("\n".join(self.messages))


@dataclass
class SourceMap:
    """Where each value of the study data came from."""

    file: str
    marks: dict[tuple, tuple[int, int]] = field(default_factory=dict)  # path -> (line, col), 1-based
    key_marks: dict[tuple, tuple[int, int]] = field(default_factory=dict)  # path -> mark of its key
    overrides: dict[tuple, str] = field(default_factory=dict)  # path -> "--set key=value"

    def where(self, path: tuple, at_key: bool = False) -> str:
        """``FILE:LINE:COL`` (or ``--set k=v``) of the deepest known prefix of ``path``."""
        for n in range(len(path), 0, -1):  # a value set by --set replaces everything below it
            if tuple(path[:n]) in self.overrides:
                return self.overrides[tuple(path[:n])]
        path = tuple(path)
        if path not in self.marks and path not in self.key_marks:
            # a key that only --set created (e.g. a misspelt block): blame that option, not line 1
            for opath, label in self.overrides.items():
                if path and opath[:len(path)] == path:
                    return label
        for n in range(len(path), -1, -1):
            prefix = tuple(path[:n])
            if at_key and n == len(path) and prefix in self.key_marks:
                line, col = self.key_marks[prefix]
                return f"{self.file}:{line}:{col}"
            if prefix in self.marks:
                line, col = self.marks[prefix]
                return f"{self.file}:{line}:{col}"
        return f"{self.file}"


@dataclass
class LoadedStudy:
    """A validated study with its model and the data it was built from."""

    study: Any
    model: Any
    path: Path
    data: dict
    source: SourceMap
    overrides: list[str]


def format_path(path) -> str:
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out or "(top level)"


def _mark(node) -> tuple[int, int]:
    return node.start_mark.line + 1, node.start_mark.column + 1


def _syntax_error(file: str, exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    context = getattr(exc, "context", None)
    text = f"{problem} ({context})" if context else f"{problem}"
    what = "unsupported YAML" if isinstance(exc, yaml.constructor.ConstructorError) else "YAML syntax error"
    if mark is not None:
        return f"{file}:{mark.line + 1}:{mark.column + 1}: {what}: {text}"
    return f"{file}: {what}: {text}"


def parse_yaml(text: str, file: str) -> tuple[Any, SourceMap]:
    """Parse YAML ``text`` into plain data plus a :class:`SourceMap`. Raises StudyError."""
    source = SourceMap(file)
    try:
        loader = Yaml12Loader(text)
        try:
            node = loader.get_single_node()
            if node is None:
                return None, source
            data = _construct(loader, node, (), source, file, [0])
        finally:
            loader.dispose()
    except StudyError:
        raise
    except yaml.YAMLError as exc:
        raise StudyError([_syntax_error(file, exc)]) from None
    except RecursionError:
        raise StudyError([f"{file}: YAML nesting too deep"]) from None
    return data, source


def _scalar(loader, node, path, file: str):
    if node.tag == _YAML11_ONLY:
        line, col = _mark(node)
        raise StudyError([f"{file}:{line}:{col}: {format_path(path)}: {yaml11_difference(node.value)}"])
    return loader.construct_object(node)


def _construct(loader, node, path, source: SourceMap, file: str, count: list):
    count[0] += 1
    if count[0] > MAX_YAML_NODES:
        line, col = _mark(node)
        raise StudyError([f"{file}:{line}:{col}: {format_path(path)}: the document expands to more than "
                          f"{MAX_YAML_NODES} values (aliases nested too deep?)"])
    source.marks.setdefault(path, _mark(node))
    if isinstance(node, yaml.MappingNode):
        loader.flatten_mapping(node)
        out = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                line, col = _mark(key_node)
                raise StudyError([f"{file}:{line}:{col}: {format_path(path)}: a key must be a plain scalar"])
            key = _scalar(loader, key_node, path, file)
            if not isinstance(key, (str, int, float, bool)) or key is None:
                key = str(key)
            if key in out:
                line, col = _mark(key_node)
                raise StudyError([f"{file}:{line}:{col}: {format_path(path + (key,))}: duplicate key '{key}'"])
            source.key_marks[path + (key,)] = _mark(key_node)
            out[key] = _construct(loader, value_node, path + (key,), source, file, count)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_construct(loader, item, path + (i,), source, file, count) for i, item in enumerate(node.value)]
    return _scalar(loader, node, path, file)


def read_study_text(path: Path) -> str:
    """The study file as text, or StudyError (missing, directory, too large, not UTF-8)."""
    file = str(path)
    if not path.exists():
        raise StudyError([f"{file}: no such file"])
    if not path.is_file():
        raise StudyError([f"{file}: not a regular file"])
    raw = path.read_bytes()
    if len(raw) > MAX_FILE_BYTES:
        raise StudyError([f"{file}: file too large for a study ({len(raw)} bytes)"])
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise StudyError([f"{file}: not a UTF-8 text file (byte {exc.start}: {raw[exc.start:exc.start + 1]!r})"]) from None
    if "\x00" in text:
        raise StudyError([f"{file}: not a text file (contains NUL bytes)"])
    return text


def parse_override(option: str) -> tuple[tuple, Any, str]:
    """``dotted.key=value`` -> (path, YAML-parsed value, option text). Raises StudyError."""
    label = f"--set {option}"
    key, sep, value = option.partition("=")
    key = key.strip()
    if not sep or not key:
        raise StudyError([f"{label}: expected --set dotted.key=value"])
    parts = key.split(".")
    if any(not p for p in parts):
        raise StudyError([f"{label}: empty component in key '{key}'"])
    path = tuple(int(p) if p.isdigit() else p for p in parts)
    try:
        parsed = parse_yaml(value, label)[0] if value.strip() else None
    except StudyError as exc:
        text = exc.messages[0]
        text = text[len(label):].lstrip(":0123456789 ") if text.startswith(label) else text
        if "YAML syntax error" in text:
            raise StudyError([f"{label}: value is not a YAML scalar or list: {text.split(': ', 1)[-1]}"]) from None
        raise StudyError([f"{label}: {text.split(': ', 1)[-1] if text.startswith('(top level)') else text}"]) from None
    if isinstance(parsed, dict):
        raise StudyError([f"{label}: value must be a scalar or a list (set nested keys one by one)"])
    return path, parsed, label


def apply_override(data: dict, path: tuple, value: Any, label: str) -> None:
    """Set ``data[path] = value``, creating intermediate mappings. Raises StudyError."""
    node = data
    for depth, part in enumerate(path[:-1]):
        if isinstance(node, list) and isinstance(part, int):
            if part >= len(node):
                raise StudyError([f"{label}: index {part} out of range at '{format_path(path[:depth + 1])}'"])
            node = node[part]
            continue
        if not isinstance(node, dict):
            raise StudyError([f"{label}: '{format_path(path[:depth])}' is not a mapping"])
        if part not in node or not isinstance(node[part], (dict, list)):
            node[part] = {}  # a scalar (e.g. `model: name`) is replaced by a mapping
        node = node[part]
    last = path[-1]
    if isinstance(node, list) and isinstance(last, int):
        if last >= len(node):
            raise StudyError([f"{label}: index {last} out of range at '{format_path(path)}'"])
        node[last] = value
    elif isinstance(node, dict):
        node[last] = value
    else:
        raise StudyError([f"{label}: '{format_path(path[:-1])}' is not a mapping"])


def _clean_loc(loc: tuple, data: Any, err_type: str) -> tuple:
    """Drop pydantic union tags from ``loc``: keep only parts that index the data.

    The last part is kept when it names a missing or unknown key.
    """
    out = []
    node = data
    for i, part in enumerate(loc):
        last = i == len(loc) - 1
        if isinstance(node, dict) and part in node:
            out.append(part)
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            out.append(part)
            node = node[part]
        elif last and isinstance(node, dict) and err_type in ("missing", "extra_forbidden"):
            out.append(part)
    return tuple(out)


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _allowed_keys(cls, path: tuple, data: Any) -> list[str] | None:
    """Field names allowed at ``path`` (the mapping holding an unknown key), best effort."""
    from pydantic import BaseModel
    import typing

    current = cls
    for part in path:
        if not (isinstance(current, type) and issubclass(current, BaseModel)):
            return None
        if part not in current.model_fields:
            return None
        ann = current.model_fields[part].annotation
        candidates = [a for a in (typing.get_args(ann) or (ann,)) if isinstance(a, type) and issubclass(a, BaseModel)]
        if not candidates:
            return None
        current = candidates[0]
    if isinstance(current, type) and issubclass(current, BaseModel):
        return list(current.model_fields)
    return None


def format_validation_error(exc: ValidationError, data: Any, source: SourceMap, cls=None) -> list[str]:
    """One ``WHERE: path: message`` line per located problem (union alternatives merged)."""
    grouped: dict[tuple, list[str]] = {}
    kinds: dict[tuple, str] = {}
    found: dict[tuple, str] = {}
    for err in exc.errors(include_url=False):
        etype = err.get("type", "")
        path = _clean_loc(tuple(err.get("loc", ())), data, etype)
        raw_last = err.get("loc", (None,))[-1] if err.get("loc") else None
        if etype == "missing" and isinstance(raw_last, int):
            msg = f"too few items (item [{raw_last}] is missing)"
        elif etype == "missing":
            msg = f"required field '{path[-1]}' is missing" if path else "required field missing"
        elif etype == "extra_forbidden":
            allowed = _allowed_keys(cls, path[:-1], data) if cls is not None else None
            msg = f"unknown key '{path[-1]}'" + (f" (allowed: {', '.join(allowed)})" if allowed else "")
        else:
            text = err.get("msg", "invalid value")
            if text.startswith("Value error, "):
                text = text[len("Value error, ") :]
            if text.startswith("Input should be "):
                text = "expected " + text[len("Input should be ") :]
            if "input" in err and "found" not in text and not isinstance(err["input"], dict):
                found.setdefault(path, _show(err["input"]))
            msg = text
        if msg not in grouped.setdefault(path, []):
            grouped[path].append(msg)
        kinds[path] = etype
    lines = []
    for path, msgs in grouped.items():
        at_key = kinds[path] == "extra_forbidden"
        tail = f", found {found[path]}" if path in found else ""
        lines.append(f"{source.where(path, at_key=at_key)}: {format_path(path)}: {' or '.join(msgs)}{tail}")
    return lines


def load_study(path, overrides: list[str] | tuple[str, ...] = (), *, with_model: bool = True) -> LoadedStudy:
    """Read, override, validate and cross-check a study file. Raises StudyError (exit 2).

    ``overrides``: ``--set dotted.key=value`` strings applied after parsing, before validation.
    With ``with_model`` the model is built (user files compiled) and names/ranges are checked.
    """
    path = Path(path)
    file = str(path)
    text = read_study_text(path)
    data, source = parse_yaml(text, file)
    if data is None:
        raise StudyError([f"{file}: empty study file (expected a mapping with at least 'kind' and 'model')"])
    if not isinstance(data, dict):
        line, col = source.marks.get((), (1, 1))
        raise StudyError(
            [f"{file}:{line}:{col}: (top level): expected a mapping of study fields, found {type(data).__name__}"]
        )
    parsed = [parse_override(o) for o in overrides]
    for opath, value, label in parsed:
        apply_override(data, opath, value, label)
        source.overrides[opath] = label
    kind = data.get("kind")
    if kind is None:
        raise StudyError(
            [f"{source.where(())}: kind: required field 'kind' is missing (known kinds: {', '.join(study_kinds())})"]
        )
    if not isinstance(kind, str) or kind not in study_kinds():
        raise StudyError(
            [f"{source.where(('kind',))}: kind: unknown study kind {_show(kind)} (known kinds: {', '.join(study_kinds())})"]
        )
    cls = get_study_class(kind)
    data.setdefault("name", path.stem)
    try:
        study = cls.model_validate(data)
    except ValidationError as exc:
        raise StudyError(format_validation_error(exc, data, source, cls)) from None
    model = None
    if with_model:
        model = _resolve_model(study, path, source)
        problems = study.check(model)
        if problems:
            raise StudyError([_located_problem(source, *problem) for problem in problems])
        from ..models.user_probe import probe_study

        probed = probe_study(study, model)  # a user model at the study's start and range ends (issue 14)
        if probed:
            raise StudyError([f"{source.where(('model', 'file'))}: model.file: {line}" for line in probed])
    return LoadedStudy(study, model, path, data, source, list(overrides))


def _located_problem(source: SourceMap, loc: tuple, msg: str, at: str = "value") -> str:
    """``WHERE: path: msg`` for a cross-field problem; ``at='key'`` points at the key itself."""
    return f"{source.where(loc, at_key=(at == 'key'))}: {format_path(loc)}: {msg}"


class _NeverRaised(Exception):
    """Stands in for an error class whose module was not imported (nothing can raise it)."""


def _resolve_model(study, path: Path, source: SourceMap):
    from ..models.user import UserModelError

    if study.model.tabulated is not None:
        from ..models.aircraft.tabulated import TabulatedModelError
    else:
        TabulatedModelError = _NeverRaised

    try:
        return study.resolve_model(path.parent)
    except KeyError as exc:
        msg = exc.args[0] if exc.args else str(exc)
        raise StudyError([f"{source.where(('model',))}: model: {msg}"]) from None
    except UserModelError as exc:
        where = source.where(("model", "file")) if study.model.file is not None else source.where(("model",))
        raise StudyError([f"{where}: model.file: {line}" for line in exc.messages]) from None
    except TabulatedModelError as exc:
        where = source.where(("model", "tabulated"))
        raise StudyError([f"{where}: model.tabulated: {line}" for line in exc.messages]) from None
