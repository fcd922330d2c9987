"""Load YAML spec files with line numbers and turn validation errors into readable messages.

Spec files are read with ruamel.yaml's round-trip loader (YAML 1.2), only to learn the line of
every key; the data handed on is converted to plain Python (``dict``, ``list``, ``str``,
``int``, ``float``, ``bool``, ``None``), so nothing of ruamel leaks into the models. The
round-trip loader never constructs arbitrary Python objects; an explicit YAML tag such as
``!!python/object`` or ``!foo`` is refused.

A pydantic :class:`~pydantic.ValidationError` is converted into a :class:`SpecError` whose
message has one line per problem, in the compiler style editors understand::

    specs/x.yaml:12: tests[1].brazilian.platen_velocity_m_s: must be > 0 (got -0.1)
    specs/x.yaml:14: tests[1].brazilian: unknown key 'foo'

Field paths use ``[i]`` for list indices and dots for mapping keys. They follow pydantic's
location, so the tag of a discriminated union (``brazilian`` above) appears in the path; the
line is that of the deepest key of the path that exists in the file.

Examples
--------
>>> data, lines = load_yaml("specs/study.yaml")          # doctest: +SKIP
>>> study = validate(Study, data, "specs/study.yaml", lines)  # doctest: +SKIP
"""
from __future__ import annotations

import datetime as _dt
import difflib
import io
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Literal, Mapping, Sequence, Union, get_args, get_origin

from pydantic import BaseModel, TypeAdapter, ValidationError
from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap, CommentedSeq, TaggedScalar
from ruamel.yaml.error import MarkedYAMLError, YAMLError
from ruamel.yaml.scalarbool import ScalarBoolean

__all__ = [
    "LineMap",
    "SpecIssue",
    "SpecError",
    "load_yaml",
    "validate",
    "load_spec",
    "dump_yaml",
    "format_path",
]

Loc = tuple[Union[str, int], ...]

MAX_FILE_BYTES = 1 << 20
"""Largest spec file read [bytes]; a spec is a page of YAML, not data."""

MAX_NODES = 100_000
"""Most values (after expanding aliases) a spec may hold: a guard against alias bombs."""

INT64_MAX = 2**63 - 1
"""Largest integer a spec may hold (seeds and counts are stored as int64)."""


# --------------------------------------------------------------------------------------------
# errors
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SpecIssue:
    """One problem found in a spec file.

    Attributes
    ----------
    file : str
        The file, as the caller named it.
    line : int or None
        1-based line number, or None when unknown (for example a missing file).
    path : str
        Field path such as ``tests[1].brazilian.platen_velocity_m_s``; empty for the file itself.
    message : str
        What is wrong, including the offending value where there is one.
    loc : tuple
        The raw location (keys and indices, including union tags) when known.
    value : object
        The offending input value when known.
    """

    file: str
    line: int | None
    path: str
    message: str
    loc: tuple = field(default=(), compare=False, repr=False)
    value: Any = field(default=None, compare=False, repr=False)

    def __str__(self) -> str:
        where = self.file if self.line is None else f"{self.file}:{self.line}"
        return f"{where}: {self.path}: {self.message}" if self.path else f"{where}: {self.message}"


class SpecError(Exception):
    """A spec file could not be read or does not validate.

    Parameters
    ----------
    file : str or os.PathLike
        The file concerned.
    line : int or None
        1-based line of the (first) problem.
    path : str
        Field path of the (first) problem; empty when the problem is the file itself.
    message : str
        Description of the (first) problem.
    issues : sequence of SpecIssue, optional
        All problems, when there are several. By default the single one described by the other
        arguments.

    Attributes
    ----------
    file, line, path, message
        Those of the first issue.
    issues : list of SpecIssue
        Every problem; ``str(error)`` lists them one per line.
    """

    def __init__(
        self,
        file: str | os.PathLike[str],
        line: int | None,
        path: str,
        message: str,
        *,
        issues: Sequence[SpecIssue] | None = None,
    ):
        first = SpecIssue(str(file), line, path, message)
        self.issues: list[SpecIssue] = list(issues) if issues else [first]
        self.file = self.issues[0].file
        self.line = self.issues[0].line
        self.path = self.issues[0].path
        self.message = self.issues[0].message
        super().__init__("\n".join(str(i) for i in self.issues))

    @classmethod
    def from_issues(cls, issues: Sequence[SpecIssue]) -> "SpecError":
        """Build an error from one or more issues.

        Parameters
        ----------
        issues : sequence of SpecIssue
            At least one issue.

        Returns
        -------
        SpecError
        """
        if not issues:
            raise ValueError("SpecError.from_issues needs at least one issue")
        i = issues[0]
        return cls(i.file, i.line, i.path, i.message, issues=issues)


# --------------------------------------------------------------------------------------------
# line map
# --------------------------------------------------------------------------------------------
class LineMap:
    """Line numbers of the keys and list items of a YAML document.

    Parameters
    ----------
    lines : mapping of tuple to int, optional
        1-based line of each data path; ``()`` is the document itself. Mapping entries record
        the line of their key, list entries the line of the item.
    """

    def __init__(self, lines: Mapping[Loc, int] | None = None):
        self._lines: dict[Loc, int] = dict(lines or {})

    def __contains__(self, path: object) -> bool:
        return path in self._lines

    def __getitem__(self, path: Loc) -> int:
        return self._lines[tuple(path)]

    def __len__(self) -> int:
        return len(self._lines)

    def __repr__(self) -> str:
        return f"LineMap({len(self._lines)} paths)"

    def get(self, path: Iterable[str | int], default: int | None = None) -> int | None:
        """Line of exactly this data path, or ``default``."""
        return self._lines.get(tuple(path), default)

    def nearest(self, loc: Iterable[str | int]) -> int | None:
        """Line of the deepest part of ``loc`` that exists in the file.

        Elements of ``loc`` that are not data (the tag pydantic inserts for a discriminated
        union, or the name of a key that is missing) are skipped.

        Parameters
        ----------
        loc : iterable of str or int
            A pydantic error location or any data path.

        Returns
        -------
        int or None
            1-based line, or None when the map is empty.
        """
        prefix: Loc = ()
        best = self._lines.get(())
        for el in loc:
            cand = prefix + (el,)
            if cand in self._lines:
                prefix = cand
                best = self._lines[cand]
        return best

    def items(self):
        """``(path, line)`` pairs."""
        return self._lines.items()


# --------------------------------------------------------------------------------------------
# loading
# --------------------------------------------------------------------------------------------
def _tag_of(node: Any) -> str | None:
    tag = getattr(node, "tag", None)
    value = getattr(tag, "value", tag)
    return value if isinstance(value, str) and value else None


def _plain(node: Any, path: Loc, lines: dict[Loc, int], file: str, line: int | None,
           budget: list[int] | None = None) -> Any:
    """Convert ruamel round-trip nodes to plain Python, recording the line of every path.

    ``budget`` holds the number of values still allowed (aliases are expanded here, so a
    few bytes of YAML can stand for billions of values).
    """
    if budget is not None:
        budget[0] -= 1
        if budget[0] < 0:
            raise SpecError(file, line, format_path(path),
                            f"the document expands to more than {MAX_NODES} values "
                            "(an alias bomb?); a spec is limited to that")
    if isinstance(node, TaggedScalar) or (isinstance(node, (CommentedMap, CommentedSeq)) and _tag_of(node)):
        raise SpecError(file, line, format_path(path), f"unsupported YAML tag {_tag_of(node)!r}")
    if isinstance(node, CommentedMap):
        out: dict[Any, Any] = {}
        for key, value in node.items():
            key_plain = _plain_scalar(key)
            try:
                kline = node.lc.key(key)[0] + 1
            except (KeyError, TypeError, AttributeError):  # merged (<<) keys have no own line
                kline = line
            sub = path + (key_plain,)
            if kline is not None:
                lines[sub] = kline
            out[key_plain] = _plain(value, sub, lines, file, kline, budget)
        return out
    if isinstance(node, CommentedSeq):
        items = []
        for i, value in enumerate(node):
            try:
                iline = node.lc.item(i)[0] + 1
            except (KeyError, TypeError, AttributeError, IndexError):
                iline = line
            sub = path + (i,)
            if iline is not None:
                lines[sub] = iline
            items.append(_plain(value, sub, lines, file, iline, budget))
        return items
    return _plain_scalar(node)


def _plain_scalar(x: Any) -> Any:
    if x is None or type(x) in (str, int, float, bool):
        return x
    if isinstance(x, (bool, ScalarBoolean)):
        return bool(x)
    if isinstance(x, str):
        return str(x)
    if isinstance(x, int):
        return int(x)
    if isinstance(x, float):
        return float(x)
    if isinstance(x, _dt.datetime):
        return _dt.datetime(x.year, x.month, x.day, x.hour, x.minute, x.second, x.microsecond, x.tzinfo)
    if isinstance(x, _dt.date):
        return _dt.date(x.year, x.month, x.day)
    if isinstance(x, tuple):
        return tuple(_plain_scalar(v) for v in x)
    return x


def load_yaml(path: str | os.PathLike[str]) -> tuple[Any, LineMap]:
    """Read a YAML file, returning plain data and the line of every key.

    Parameters
    ----------
    path : str or os.PathLike
        The file. It is named in errors exactly as given.

    Returns
    -------
    data : object
        Plain Python data (``dict``, ``list``, scalars); ``None`` for an empty document.
    linemap : LineMap
        1-based line of every key and list item, by data path.

    Raises
    ------
    SpecError
        The file is missing or unreadable, is not valid YAML (with the line of the problem),
        has a duplicate key, or uses an explicit YAML tag.
    """
    file = str(path)
    p = Path(path)
    if not p.exists():
        raise SpecError(file, None, "", "file not found")
    if p.is_dir():
        raise SpecError(file, None, "", "is a directory, not a YAML file")
    try:
        size = p.stat().st_size
        if size > MAX_FILE_BYTES:
            raise SpecError(file, None, "", f"file is {size} bytes; a spec may have at most "
                                            f"{MAX_FILE_BYTES} bytes")
        text = p.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(file, None, "", f"cannot read file: {exc}") from exc
    yaml = YAML(typ="rt")
    try:
        node = yaml.load(text)
    except RecursionError:
        raise SpecError(file, None, "", "invalid YAML: nested too deeply") from None
    except MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        what = exc.problem or exc.context or "invalid YAML"
        if exc.context and exc.problem and exc.context_mark is not None:
            what += f" ({exc.context} at line {exc.context_mark.line + 1})"
        col = f", column {mark.column + 1}" if mark is not None else ""
        raise SpecError(file, line, "", f"invalid YAML{col}: {what}") from exc
    except YAMLError as exc:
        raise SpecError(file, None, "", f"invalid YAML: {exc}") from exc
    lines: dict[Loc, int] = {}
    root_line = None
    lc = getattr(node, "lc", None)
    if lc is not None and getattr(lc, "line", None) is not None:
        root_line = lc.line + 1
    elif node is not None:
        root_line = 1
    if root_line is not None:
        lines[()] = root_line
    try:
        data = _plain(node, (), lines, file, root_line, [MAX_NODES])
    except RecursionError:
        raise SpecError(file, None, "", "invalid YAML: nested too deeply") from None
    return data, LineMap(lines)


# --------------------------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------------------------
#: union tags left out of error paths: the run spec's specimen union, 2D or 3D by shape
#: (rocklab.spec.models.AnySpecimen)
HIDDEN_TAGS = ("<2d>", "<3d>")


def format_path(loc: Iterable[str | int]) -> str:
    """Render a location as ``a.b[1].c``.

    Parameters
    ----------
    loc : iterable of str or int
        Keys (rendered with dots) and list indices (rendered as ``[i]``).

    Returns
    -------
    str
    """
    out = ""
    for el in loc:
        if isinstance(el, int) and not isinstance(el, bool):
            out += f"[{el}]"
        else:
            out += ("." if out else "") + str(el)
    return out


def _fmt_value(x: Any, limit: int = 60) -> str:
    if isinstance(x, dict):
        return "a mapping"
    if isinstance(x, (list, tuple)):
        return "a list"
    s = repr(x)
    return s if len(s) <= limit else s[: limit - 3] + "..."


def _num(x: Any) -> str:
    """A bound as written by a person: ``0`` rather than ``0.0``."""
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e15:
        return str(int(x))
    return str(x)


def _data_walk(data: Any, loc: Loc) -> tuple[Loc, list[bool]]:
    """Follow ``loc`` through ``data``; return the data path and which elements were data."""
    cur = data
    path: Loc = ()
    is_data: list[bool] = []
    for el in loc:
        if isinstance(cur, dict) and el in cur:
            cur = cur[el]
            path += (el,)
            is_data.append(True)
        elif isinstance(cur, list) and isinstance(el, int) and 0 <= el < len(cur):
            cur = cur[el]
            path += (el,)
            is_data.append(True)
        else:
            is_data.append(False)
    return path, is_data


_TYPE_WORDS = {
    "float_type": "must be a number",
    "float_parsing": "must be a number",
    "int_type": "must be an integer",
    "int_parsing": "must be an integer",
    "int_from_float": "must be an integer",
    "bool_type": "must be true or false",
    "bool_parsing": "must be true or false",
    "string_type": "must be a string",
    "dict_type": "must be a mapping",
    "model_type": "must be a mapping",
    "model_attributes_type": "must be a mapping",
    "list_type": "must be a list",
    "tuple_type": "must be a list",
    "finite_number": "must be a finite number",
    "none_required": "must be null",
}


#: pydantic's bound errors: the words and the context key of the bound
_BOUND_WORDS = {
    "greater_than": ("must be >", "gt"), "greater_than_equal": ("must be >=", "ge"),
    "less_than": ("must be <", "lt"), "less_than_equal": ("must be <=", "le"),
    "multiple_of": ("must be a multiple of", "multiple_of"),
}
#: pydantic's length errors: the words, the context key of the length and what is counted
_LENGTH_WORDS = {
    "string_too_short": ("must have at least", "min_length", "character(s)"),
    "string_too_long": ("must have at most", "max_length", "character(s)"),
    "too_short": ("must have at least", "min_length", "item(s)"),
    "too_long": ("must have at most", "max_length", "item(s)"),
}


def _message(err: Mapping[str, Any]) -> str:
    """A short message for one pydantic error (without the location)."""
    typ = err.get("type", "")
    ctx = err.get("ctx") or {}
    msg = str(err.get("msg", ""))
    if typ in _BOUND_WORDS:
        words, key = _BOUND_WORDS[typ]
        text = f"{words} {_num(ctx.get(key))}"
    elif typ in _LENGTH_WORDS:
        words, key, unit = _LENGTH_WORDS[typ]
        text = f"{words} {ctx.get(key)} {unit}"
    elif typ == "string_pattern_mismatch":
        text = f"must match the pattern {ctx.get('pattern')!r}"
    elif typ in ("literal_error", "enum"):
        text = f"must be one of {ctx.get('expected')}"
    elif typ in ("value_error", "assertion_error"):
        text = msg
        for prefix in ("Value error, ", "Assertion failed, "):
            if text.startswith(prefix):
                text = text[len(prefix):]
    elif typ in _TYPE_WORDS:
        text = _TYPE_WORDS[typ]
    else:
        text = msg[:1].lower() + msg[1:] if msg else typ
    inp = err.get("input")
    if typ in ("value_error", "assertion_error") and (inp is None or isinstance(inp, (dict, list))):
        return text  # a model-level check or an absent optional key: no useful "got"
    return f"{text} (got {_fmt_value(inp)})"


def _model_at(tp: Any, loc: Loc) -> type[BaseModel] | None:
    """Best-effort: the pydantic model that ``loc`` points into (for key suggestions)."""
    for el in loc:
        tp = _unwrap(tp, el)
        if tp is None:
            return None
    tp = _strip_annotated(tp)
    return tp if isinstance(tp, type) and issubclass(tp, BaseModel) else None


def _strip_annotated(tp: Any) -> Any:
    while get_origin(tp) is not None and getattr(tp, "__metadata__", None) is not None:
        tp = get_args(tp)[0]
    return tp


def _unwrap(tp: Any, el: str | int) -> Any:
    tp = _strip_annotated(tp)
    origin = get_origin(tp)
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        field = tp.model_fields.get(el) if isinstance(el, str) else None
        if field is None:
            for f in tp.model_fields.values():  # aliases
                if f.alias == el:
                    field = f
                    break
        return field.annotation if field is not None else None
    if origin in (list, tuple, set, frozenset, Sequence) and isinstance(el, int):
        args = get_args(tp)
        return args[0] if args else None
    if origin in (dict, Mapping):
        args = get_args(tp)
        return args[1] if len(args) == 2 else None
    args = [_strip_annotated(a) for a in get_args(tp)] if origin is not None else []
    if args:  # a union: the element is a discriminator tag or a member's name
        for a in args:
            if isinstance(a, type) and issubclass(a, BaseModel):
                for f in a.model_fields.values():
                    if get_origin(f.annotation) is not None and el in get_args(f.annotation):
                        return a  # Literal tag
                if a.__name__ == el:
                    return a
        members = [a for a in args if a is not type(None)]
        if len(members) == 1:
            return _unwrap(members[0], el)
    return None


def validate(
    model_cls: Any,
    data: Any,
    path: str | os.PathLike[str],
    linemap: LineMap | None = None,
) -> Any:
    """Validate ``data`` against a pydantic model, reporting errors with file, line and path.

    Parameters
    ----------
    model_cls : type
        A pydantic model class, or any type pydantic's ``TypeAdapter`` accepts.
    data : object
        Plain data, typically from :func:`load_yaml`.
    path : str or os.PathLike
        The file the data came from (named in messages as given).
    linemap : LineMap, optional
        Lines from :func:`load_yaml`; without it messages carry no line number.

    Returns
    -------
    object
        The validated model instance.

    Raises
    ------
    SpecError
        One issue per pydantic error, each ``file:line: path: message``. Unknown keys read
        ``unknown key 'foo'`` (with a suggestion when a known key is close); values that fail a
        bound read ``must be > 0 (got -0.1)``.
    """
    linemap = linemap or LineMap()
    file = str(path)
    bad = [SpecIssue(file, linemap.nearest(loc), format_path(loc), msg, loc=loc, value=v)
           for loc, v, msg in _bad_numbers(data, ())]
    # A bool where the model's type takes a number, found from the type before validation, so
    # that no validator downstream (a size check, say) sees ``true`` as 1.0 and blames another
    # field: one rule at the boundary for every model, not a check per field.
    bad += [SpecIssue(file, linemap.nearest(loc), format_path(loc),
                      f"must be {kind}, not true/false (got {v!r})", loc=loc, value=v)
            for loc, v, kind in _bools_where_numbers(model_cls, data, ())]
    if bad:
        raise SpecError.from_issues(bad)
    try:
        if isinstance(model_cls, type) and issubclass(model_cls, BaseModel):
            obj = model_cls.model_validate(data)
        else:
            obj = TypeAdapter(model_cls).validate_python(data)
    except ValidationError as exc:
        raise SpecError.from_issues(_issues(model_cls, data, file, linemap, exc.errors())) from None
    bools = [SpecIssue(file, linemap.nearest(loc), format_path(loc),
                       f"must be a number, not true/false (got {v!r})", loc=loc, value=v)
             for loc, v in _bools_read_as_numbers(data, obj, ())]
    if bools:
        raise SpecError.from_issues(bools)
    return obj


def _bad_numbers(data: Any, loc: Loc) -> Iterable[tuple[Loc, Any, str]]:
    """Non-finite floats and integers beyond int64, wherever they are in ``data``."""
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _bad_numbers(v, loc + (k,))
    elif isinstance(data, (list, tuple)):
        for i, v in enumerate(data):
            yield from _bad_numbers(v, loc + (i,))
    elif isinstance(data, float) and not math.isfinite(data):
        yield loc, data, f"must be a finite number (got {_fmt_value(data)})"
    elif isinstance(data, int) and not isinstance(data, bool) and abs(data) > INT64_MAX:
        yield loc, data, (f"must fit a 64-bit integer, |value| <= {INT64_MAX} "
                          f"(got {_fmt_value(data)})")


_NUMBER_TYPES = (int, float)


def _takes_number(tp: Any) -> bool:
    """Whether a field of type ``tp`` would read a bool as a number (and takes no bool)."""
    tp = _strip_annotated(tp)
    if tp is bool:
        return False
    if isinstance(tp, type):
        return issubclass(tp, _NUMBER_TYPES) and not issubclass(tp, bool)
    if get_origin(tp) is Union or type(tp).__name__ == "UnionType":
        members = [_strip_annotated(a) for a in get_args(tp) if a is not type(None)]
        if any(m is bool for m in members):
            return False
        return any(_takes_number(m) for m in members)
    return False


def _integer_only(tp: Any) -> bool:
    """Whether every numeric member of ``tp`` is an integer type."""
    tp = _strip_annotated(tp)
    if isinstance(tp, type):
        return issubclass(tp, int)
    members = [_strip_annotated(a) for a in get_args(tp) if a is not type(None)]
    return all(_integer_only(m) for m in members if _takes_number(m))


def _union_member(tp: Any, data: Any) -> Any:
    """The member of a union that ``data`` is meant for (by a Literal tag, or the only model)."""
    members = [_strip_annotated(a) for a in get_args(tp) if a is not type(None)]
    if isinstance(data, Mapping):
        models = [m for m in members if isinstance(m, type) and issubclass(m, BaseModel)]
        for m in models:
            for name, f in m.model_fields.items():
                tag = _strip_annotated(f.annotation)
                key = f.alias or name
                if get_origin(tag) is Literal and key in data:
                    try:
                        if data[key] in get_args(tag):
                            return m
                    except TypeError:  # an unhashable tag value
                        pass
        if len(models) == 1:
            return models[0]
        dicts = [m for m in members if get_origin(m) in (dict, Mapping)]
        return dicts[0] if len(dicts) == 1 and not models else None
    if isinstance(data, list):
        seqs = [m for m in members if get_origin(m) in (list, tuple, set, frozenset, Sequence)]
        return seqs[0] if len(seqs) == 1 else None
    return None


def _bools_where_numbers(tp: Any, data: Any, loc: Loc) -> Iterable[tuple[Loc, Any, str]]:
    """``true``/``false`` in ``data`` where the type ``tp`` (walked alongside) takes a number.

    Walks models (fields by name or alias), mappings, sequences and unions (the member chosen by
    its ``Literal`` tag, as a discriminated union chooses it). Where the type is unknown the walk
    stops; :func:`_bools_read_as_numbers` still checks the validated object there.
    """
    tp = _strip_annotated(tp)
    if tp is None or tp is Any:
        return
    if isinstance(data, bool):
        if _takes_number(tp):
            yield loc, data, "an integer" if _integer_only(tp) else "a number"
        return
    origin = get_origin(tp)
    if origin is Union or type(tp).__name__ == "UnionType":
        member = _union_member(tp, data)
        if member is not None:
            yield from _bools_where_numbers(member, data, loc)
        return
    if isinstance(data, Mapping):
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            fields = tp.model_fields
            by_alias = {f.alias: f for f in fields.values() if f.alias}
            for k, v in data.items():
                f = fields.get(k) if isinstance(k, str) else None
                f = f or by_alias.get(k)
                if f is not None:
                    yield from _bools_where_numbers(f.annotation, v, loc + (k,))
        elif origin in (dict, Mapping):
            args = get_args(tp)
            if len(args) == 2:
                for k, v in data.items():
                    yield from _bools_where_numbers(args[1], v, loc + (k,))
    elif isinstance(data, list) and origin in (list, tuple, set, frozenset, Sequence):
        args = get_args(tp)
        if origin is tuple and args and args[-1] is not Ellipsis:
            for i, v in enumerate(data[:len(args)]):
                yield from _bools_where_numbers(args[i], v, loc + (i,))
        elif args:
            for i, v in enumerate(data):
                yield from _bools_where_numbers(args[0], v, loc + (i,))


_NOTHING = object()


def _child(obj: Any, key: Any) -> Any:
    """The part of a validated object at one data key (or ``_NOTHING``)."""
    if isinstance(obj, BaseModel) and isinstance(key, str):
        fields = type(obj).model_fields
        if key not in fields:
            key = next((n for n, f in fields.items() if f.alias == key), key)
        return getattr(obj, key, _NOTHING)
    if isinstance(obj, Mapping):
        return obj.get(key, _NOTHING)
    if isinstance(obj, (list, tuple)) and isinstance(key, int) and 0 <= key < len(obj):
        return obj[key]
    return _NOTHING


def _bools_read_as_numbers(data: Any, obj: Any, loc: Loc) -> Iterable[tuple[Loc, Any]]:
    """``true``/``false`` that validation turned into a number (``emod_gpa: true`` is not 1)."""
    if obj is _NOTHING:
        return
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _bools_read_as_numbers(v, _child(obj, k), loc + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _bools_read_as_numbers(v, _child(obj, i), loc + (i,))
    elif isinstance(data, bool) and isinstance(obj, (int, float)) and not isinstance(obj, bool):
        yield loc, data


def _issues(model_cls: Any, data: Any, file: str, linemap: LineMap, errors: list[dict]) -> list[SpecIssue]:
    issues: list[SpecIssue] = []
    # Smart (non-discriminated) unions report one error per member, located at
    # ``loc + (member,)``. Merge those that share a data path into one line.
    groups: dict[tuple, list[dict]] = {}
    order: list[tuple] = []
    # the run spec's specimen union tags (HIDDEN_TAGS) are not data and
    # say nothing the shape does not: out of every path, as if the union were one model
    errors = [dict(e, loc=tuple(el for el in e.get("loc", ()) if el not in HIDDEN_TAGS))
              for e in errors]
    for err in errors:
        loc = tuple(err.get("loc", ()))
        dpath, is_data = _data_walk(data, loc)
        trailing = 0
        while trailing < len(is_data) and not is_data[len(is_data) - 1 - trailing]:
            trailing += 1
        if err.get("type") not in ("missing", "extra_forbidden") and trailing and err.get("type") != "union_tag_invalid":
            key = ("union", loc[: len(loc) - trailing])
        else:
            key = ("single", id(err))
        if key not in groups:
            groups[key] = []
            order.append(key)
        groups[key].append(err)
    for key in order:
        errs = groups[key]
        if key[0] == "union" and len(errs) > 1:
            loc = key[1]
            texts: list[str] = []
            for e in errs:
                t = _message(e).rsplit(" (got ", 1)[0]
                if texts and t.startswith("must be "):
                    t = t[len("must be "):]
                if t not in texts:
                    texts.append(t)
            msg = " or ".join(texts) + f" (got {_fmt_value(errs[0].get('input'))})"
            issues.append(
                SpecIssue(file, linemap.nearest(loc), format_path(loc), msg, loc=loc, value=errs[0].get("input"))
            )
            continue
        for err in errs:
            issues.append(_one_issue(model_cls, file, linemap, err))
    return issues


def _one_issue(model_cls: Any, file: str, linemap: LineMap, err: dict) -> SpecIssue:
    loc = tuple(err.get("loc", ()))
    typ = err.get("type")
    value = err.get("input")

    def issue(line_loc: Loc, path_loc: Loc, msg: str) -> SpecIssue:
        return SpecIssue(file, linemap.nearest(line_loc), format_path(path_loc), msg, loc=loc, value=value)

    if typ == "extra_forbidden" and loc:
        key = loc[-1]
        msg = f"unknown key {key!r}"
        model = _model_at(model_cls, loc[:-1])
        if model is not None and isinstance(key, str):
            known = [f.alias or n for n, f in model.model_fields.items()]
            close = difflib.get_close_matches(key, known, n=1)
            if close:
                msg += f" (did you mean {close[0]!r}?)"
        return issue(loc, loc[:-1], msg)
    if typ == "missing" and loc:
        value = None
        return issue(loc, loc, "missing required key")
    if typ == "value_error" and not loc:
        # a model-level check may name its field: "tests[2].ucs.specimen: unknown specimen ..."
        text = _message(err)
        m = _LEADING_PATH.match(text)
        if m and _parse_path(m.group(1))[:1] in linemap:
            sub = _parse_path(m.group(1))
            return SpecIssue(file, linemap.nearest(sub), m.group(1), text[m.end():], loc=sub,
                             value=value)
    if typ in ("union_tag_invalid", "union_tag_not_found"):
        ctx = err.get("ctx") or {}
        disc = str(ctx.get("discriminator", "")).strip("'\"")
        if typ == "union_tag_invalid":
            sub = loc + (disc,) if disc else loc
            value = ctx.get("tag")
            msg = f"unknown value {ctx.get('tag')!r}; expected one of {ctx.get('expected_tags')}"
            return issue(sub, sub, msg)
        return issue(loc, loc, f"missing required key {disc!r} (it selects the kind of entry)")
    return issue(loc, loc, _message(err))


_LEADING_PATH = re.compile(r"^([A-Za-z_][\w-]*(?:\[\d+\]|\.[\w-]+)*): ")


def _parse_path(text: str) -> Loc:
    """``a.b[1].c`` -> ``("a", "b", 1, "c")`` (the inverse of :func:`format_path`)."""
    return tuple(int(t[1:-1]) if t.startswith("[") else t
                 for t in re.findall(r"\[\d+\]|[^.\[\]]+", text))


def load_spec(model_cls: Any, path: str | os.PathLike[str]) -> Any:
    """Load a YAML file and validate it: :func:`load_yaml` followed by :func:`validate`.

    Parameters
    ----------
    model_cls : type
        The pydantic model (or type) of the file's content.
    path : str or os.PathLike
        The YAML file.

    Returns
    -------
    object
        The validated instance.

    Raises
    ------
    SpecError
        As :func:`load_yaml` and :func:`validate`.
    """
    data, lines = load_yaml(path)
    return validate(model_cls, data, path, lines)


# --------------------------------------------------------------------------------------------
# dumping
# --------------------------------------------------------------------------------------------
def _to_plain(x: Any) -> Any:
    if isinstance(x, Mapping):
        return {_to_plain(k): _to_plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_to_plain(v) for v in x]
    if isinstance(x, os.PathLike):
        return os.fspath(x)
    item = getattr(x, "item", None)  # numpy scalars
    if item is not None and callable(item) and getattr(x, "shape", None) == ():
        return item()
    tolist = getattr(x, "tolist", None)  # numpy arrays
    if tolist is not None and callable(tolist) and hasattr(x, "shape"):
        return tolist()
    return x


#: characters a YAML reader takes for line breaks (NEL, LS, PS) or drops (BOM) inside a plain or
#: single-quoted scalar; a string holding one is written double-quoted, where they are escaped
_YAML_FRAGILE = frozenset("\x85\u2028\u2029\ufeff")


def _represent_str(representer, data: str):
    style = '"' if any(c in _YAML_FRAGILE for c in data) else None
    return representer.represent_scalar("tag:yaml.org,2002:str", data, style=style)


def dump_yaml(data: Any) -> str:
    """Dump plain data to YAML text with ruamel's safe dumper.

    Mapping order is kept (keys are not sorted), block style is used throughout and floats are
    written with ``repr`` precision, so :func:`load_yaml` reads back exactly the same values.
    Tuples, paths and numpy scalars/arrays are converted to lists, strings and Python numbers.

    Parameters
    ----------
    data : object
        Plain data: dicts, lists and scalars.

    Returns
    -------
    str
        The YAML document.
    """
    yaml = YAML(typ="safe", pure=True)
    yaml.default_flow_style = False
    yaml.allow_unicode = True
    yaml.width = 4096
    yaml.representer.sort_base_mapping_type_on_output = False
    yaml.representer.add_representer(str, _represent_str)
    buf = io.StringIO()
    yaml.dump(_to_plain(data), buf)
    return buf.getvalue()
