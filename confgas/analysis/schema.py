"""The scene schema: tables declared as key specs, validated with pydantic v2, rendered as docs.

A table is declared once, as ``{key: (type, default, meaning)}``: ``default`` ``...`` marks a
required key, ``None`` an optional one that stays absent unless given; a ``dict`` type is a
sub-table, ``[dict]`` a list of them, ``complex`` a complex amplitude (a number or ``[re, im]``).
Types carry their ranges as ``annotated_types`` constraints (``Annotated[float, Gt(0)]``), so the
MD and PDE modules declare their tables (``confgas.md.scene.KEYS``, ``confgas.pde.run.SCENE_KEYS``)
without depending on the validator.  :func:`table` makes the pydantic model of a spec,
:func:`validate` checks data against a model and raises :class:`SceneError` listing every
problem by its dotted key, :func:`render_table` writes a table's reference (docs/scenes.md is
made by :func:`confgas.analysis.scene.reference`).

Why pydantic v2 rather than attrs + cattrs: one validation pass reports every error with its
location (cattrs raises nested exception groups to unpick); ``annotated_types`` constraints and
``Literal`` are validated natively (attrs needs a validator per field); strict mode refuses
``true`` for a number and ``"3"`` for an integer without custom hooks; and models are made from
plain specs at run time (``create_model``), so a component's table stays a plain dict in the
module that uses it, with no dependency on the validator there.
"""

import difflib
import json
import types
import typing
from typing import Annotated, Any, Literal

import annotated_types as at
from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    create_model,
    model_validator,
)
from pydantic_core import PydanticCustomError

from ..params import complex_amplitude


class SceneError(ValueError):
    """A scene that does not fit the schema; the message lists every problem, one per line."""


def _amplitude(value, info: ValidationInfo):
    complex_amplitude(info.field_name, value)
    return value


AMPLITUDE = Annotated[Any, AfterValidator(_amplitude)]


class Table(BaseModel):
    """A scene table: strict types (no ``true`` for a number, no ``"3"`` for an integer), finite
    numbers, unknown keys refused with the closest known one."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)

    @model_validator(mode="before")
    @classmethod
    def _known_keys(cls, data):
        if isinstance(data, dict):
            for key in data:
                if key not in cls.model_fields:
                    raise PydanticCustomError("unknown_key", "unknown key {key}", {"key": key, "hint": hint(
                        key, cls.model_fields)})
        return data


def hint(key, allowed) -> str:
    """``did you mean 'y'?`` (difflib), or the allowed keys when none is close."""
    close = difflib.get_close_matches(str(key), list(allowed), n=1)
    return f"did you mean {close[0]!r}?" if close else f"allowed: {', '.join(sorted(allowed))}"


def _type(annotation, name):
    """The pydantic type of a spec type: sub-tables become models, ``complex`` an amplitude."""
    if isinstance(annotation, dict):
        return table(name, annotation)
    if isinstance(annotation, list):
        return list[table(name, annotation[0])]
    return AMPLITUDE if annotation is complex else annotation


def table(name: str, keys: dict, base=Table) -> type[Table]:
    """The pydantic model of the table ``name`` declared by ``keys`` (module docstring)."""
    fields = {}
    for key, (annotation, default, doc) in keys.items():
        kind = _type(annotation, f"{name}.{key}")
        fields[key] = (kind | None if default is None else kind, Field(default, description=doc))
    return create_model(name, __base__=base, **fields)


def validate(model: type[Table], data, prefix="") -> dict:
    """``data`` checked against ``model``, defaults filled in, optional keys not given left out;
    :class:`SceneError` naming every bad key (``prefix`` + its dotted path)."""
    try:
        return model.model_validate(data).model_dump(exclude_none=True)
    except ValidationError as err:
        raise SceneError("\n".join(messages(err, model, prefix))) from None


def messages(err: ValidationError, model, prefix="") -> list[str]:
    """One line per error of ``err``: ``key.path = value: what is wrong``."""
    lines = []
    for e in err.errors(include_url=False):
        path, field = _locate(model, e["loc"])
        where = ".".join(p for p in (prefix, *path) if p)
        if e["type"] == "unknown_key":
            lines.append(f"unknown key {e['ctx']['key']!r} in {f'[{where}]' if where else 'the scene'}; "
                         f"{e['ctx']['hint']}")
        elif e["type"] == "missing":
            lines.append(f"{where}: required ({field.description})")
        else:
            lines.append(f"{where} = {e['input']!r}: {e['msg'].removeprefix('Value error, ')}")
    return lines


def _locate(model, loc):
    """(the error location without pydantic's union-member tags, the field it names)."""
    path, field, current = [], None, model
    for part in loc:
        if isinstance(part, int):
            path.append(str(part))
        elif current is not None and part in current.model_fields:
            path.append(part)
            field = current.model_fields[part]
            current = _inner(field.annotation)
    return path, field


def _inner(annotation):
    """The table model inside a field's type (``Model``, ``Model | None``, ``list[Model]``), if any."""
    if isinstance(annotation, type) and issubclass(annotation, Table):
        return annotation
    for arg in typing.get_args(annotation):
        found = _inner(arg)
        if found is not None:
            return found
    return None


# --- reference rendering -----------------------------------------------------------------------

def describe(annotation) -> str:
    """A spec type in words: ``number in (0, 1]``, ``list of integer >= 1, length 2``, ..."""
    if annotation is complex:
        return "number or [re, im]"
    if annotation is Any:
        return "any"
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin is Annotated:
        return ", ".join([describe(args[0]), *(_constraint(m) for m in args[1:])])
    if origin is Literal:
        return " or ".join(_toml(a) for a in args) if len(args) < 3 else f"one of {', '.join(_toml(a) for a in args)}"
    if origin is list:
        return f"list of {describe(args[0])}"
    if origin in (typing.Union, types.UnionType):
        return " or ".join(describe(a) for a in args)
    return {float: "number", int: "integer", str: "string", bool: "boolean"}.get(annotation, str(annotation))


def _constraint(meta) -> str:
    if isinstance(meta, at.Interval):
        lo = f"({meta.gt:g}" if meta.gt is not None else f"[{meta.ge:g}"
        hi = f"{meta.lt:g})" if meta.lt is not None else f"{meta.le:g}]"
        return f"in {lo}, {hi}"
    if isinstance(meta, at.Len):
        return f"length {meta.min_length}" if meta.min_length == meta.max_length else \
            f"length {meta.min_length} to {meta.max_length}"
    symbols = {at.Gt: (">", "gt"), at.Ge: (">=", "ge"), at.Lt: ("<", "lt"), at.Le: ("<=", "le"),
               at.MinLen: ("length >=", "min_length")}
    symbol, attr = symbols[type(meta)]
    return f"{symbol} {getattr(meta, attr):g}"


def _toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_toml(v)}" for k, v in value.items()) + "}"
    return repr(value)


def _cell(text) -> str:
    return text.replace("|", "\\|")


def render_table(name: str, keys: dict, doc: str) -> str:
    """Markdown reference of the table ``name`` (its sub-tables follow it)."""
    rows, subs = [], []
    for key, (annotation, default, meaning) in keys.items():
        if isinstance(annotation, dict):
            kind, subs = f"table `[{name}.{key}]`", [*subs, (f"{name}.{key}", annotation)]
        elif isinstance(annotation, list):
            kind, subs = f"list of tables `[{name}.{key}]`", [*subs, (f"{name}.{key}", annotation[0])]
        else:
            kind = describe(annotation)
        shown = "required" if default is ... else "optional" if default is None else f"`{_toml(default)}`"
        rows.append(f"| `{key}` | {_cell(kind)} | {_cell(shown)} | {_cell(meaning)} |")
    header = f"### `[{name}]`\n\n{doc}\n\n| key | type | default | meaning |\n|---|---|---|---|\n"
    text = header + "\n".join(rows) + "\n"
    for sub, spec in subs:
        text += "\n" + render_table(sub, spec, f"`{sub.rpartition('.')[2]}` in `[{name}]`.")
    return text
