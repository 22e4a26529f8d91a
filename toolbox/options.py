"""The options machinery that the planner, the motion and the scenario share: a field declared with
:func:`opt` carries its scenario key, doc, accepted types, choices and minimum; :func:`check_fields`
validates a dataclass of such fields and raises :class:`OptionError` naming the key; the scenario
schema's sections, docs/scenarios.md and the CLI flags are generated from the same metadata.

The option dataclasses live with what they configure: ``toolbox.plan.options.PlannerOptions``
(``planner.*``), ``toolbox.motion.settings.MotionSettings`` (``motion.*``).
"""
from __future__ import annotations

import difflib
from dataclasses import MISSING, field, fields, make_dataclass
from typing import Any, Callable

from toolbox.errors import ToolboxError

__all__ = ["OptionError", "opt", "allowed_values", "check_fields", "option_fields", "section_schema",
           "options_from_section", "options_to_dict", "weights_base", "NUMBER"]

NUMBER = (int, float)
_NUM = NUMBER


class OptionError(ToolboxError):
    """A planner option with a value it cannot take. ``key`` is the scenario key
    (``planner.priorities``), ``value`` what was given, ``allowed`` the valid values if a choice."""

    def __init__(self, key: str, value: Any, reason: str, allowed: list | None = None):
        self.key, self.value, self.allowed = key, value, list(allowed) if allowed is not None else None
        self.reason = reason
        super().__init__(f"{key}: {reason}")


def opt(default, key: str, doc: str, types: tuple, choices: Callable | tuple | None = None, minimum: float | None = None,
        cli: str | None = None, each: Callable | tuple | None = None):
    """A field with its scenario key (under ``planner.``), doc, accepted types, choices (values
    allowed, or a callable giving them), minimum, CLI flag, and choices for each list item."""
    meta = {"key": key, "doc": doc, "types": types, "choices": choices, "minimum": minimum, "cli": cli,
            "each": each}
    if isinstance(default, (list, dict)):
        return field(default_factory=lambda d=default: type(d)(d), metadata=meta)
    return field(default=default, metadata=meta)


def allowed_values(spec) -> list:
    return list(spec() if callable(spec) else spec)


def check_fields(obj, section: str) -> None:
    """Validate every field of a dataclass declared with :func:`opt` (scenario keys under ``section``)."""
    for f in fields(obj):
        _check(f, getattr(obj, f.name), section)


def _check(f, value, section: str = "planner") -> None:
    m = f.metadata
    key = f"{section}.{m['key']}"
    types = m["types"]
    if (isinstance(value, bool) and bool not in types) or not isinstance(value, types):
        names = "integer" if tuple(types) == (int,) else "/".join(
            dict.fromkeys("number" if t in _NUM else t.__name__ for t in types))
        raise OptionError(key, value, f"expected {names}, got {type(value).__name__} {value!r}")
    if m["choices"] is not None:
        _choice(key, value, allowed_values(m["choices"]))
    if m["each"] is not None:
        allowed = allowed_values(m["each"])
        for i, item in enumerate(value):
            _choice(f"{key}[{i}]", item, allowed)
    if m["minimum"] is not None and value < m["minimum"]:
        raise OptionError(key, value, f"expected a number >= {m['minimum']}, got {value!r}")


def _choice(key: str, value, allowed: list) -> None:
    if value not in allowed:
        close = difflib.get_close_matches(str(value), [str(a) for a in allowed], n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise OptionError(key, value, f"unknown value {value!r}{hint}; allowed: {', '.join(map(str, allowed))}",
                          allowed)


def option_fields(cls):
    """The option fields of the dataclass ``cls`` with their metadata, in order."""
    return list(fields(cls))


def _default(f):
    return f.default_factory() if f.default is MISSING else f.default


def section_schema(cls) -> dict:
    """The scenario schema's section of an options dataclass: nested {key: (types, default, doc)}."""
    out: dict = {}
    for f in option_fields(cls):
        m = f.metadata
        node = out
        parts = m["key"].split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = (m["types"], _default(f), m["doc"])
    return out


def options_from_section(section: dict, cls, **extra):
    """An instance of ``cls`` from a validated scenario section (nested keys)."""
    values = {}
    for f in option_fields(cls):
        node = section
        for p in f.metadata["key"].split("."):
            node = node[p]
        values[f.name] = node
    values.update(extra)
    return cls(**values)


def options_to_dict(options) -> dict:
    """{scenario key: value} (flat, e.g. ``weights.stability``), for plan.json."""
    return {f.metadata["key"]: getattr(options, f.name) for f in option_fields(type(options))}


def weights_base(name: str, weights) -> type:
    """A dataclass with one option field per cost weight, to derive an options dataclass from:
    ``w_<cost>`` (scenario key ``weights.<cost>``, a number >= 0) for each (cost, default, doc) of
    ``weights`` (e.g. :func:`toolbox.nlp.registry.weight_options`)."""
    return make_dataclass(name, [(f"w_{cost}", float, opt(float(default), f"weights.{cost}", doc, NUMBER, minimum=0.0))
                                 for cost, default, doc in weights])
