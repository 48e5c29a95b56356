"""The strict YAML reader of every user-edited YAML file the project reads (config, scenarios, model, twin,
claims, literature tables).

:func:`read_yaml` parses with :class:`StrictLoader`, a :class:`yaml.SafeLoader` subclass that refuses what
PyYAML's ``safe_load`` lets through silently:

* a **repeated mapping key** (``safe_load`` keeps the last value);
* **anchors and aliases** (``&name`` / ``*name``): nested aliases expand exponentially ("billion laughs",
  which hung preprocessing). Refused everywhere except in ``scenarios.yaml``, whose documented templates use
  them; there :class:`TemplateLoader` caps the expansion (no alias inside an anchored block, at most
  :data:`MAX_ALIASES` aliases);
* the **``__use_yte__``** top-level key: Snakemake evaluates such a file as a YTE template (Python
  expressions) when it loads a config file; the project never does, so the key is refused where the project
  reads YAML itself, rather than silently meaning something else to the two readers;
* a plain (unquoted) number written like ``1e6`` or ``1.0e6``: YAML 1.1 (PyYAML, and Snakemake's loader)
  reads it as the *text* "1e6", not a number; it is refused with a plain message saying how to write it
  (``1.0e+6``), so that the project and Snakemake never read the same file differently.

Every error is a :class:`~emgsim.errors.ConfigError` of one line naming the file and the line (1-based).
Imports only :mod:`emgsim.errors`.

Speed: where PyYAML was built with libyaml, :func:`parse_yaml` first reads with libyaml's C scanner and
parser under the same composer, resolver and constructor rules (10-20 times faster: 2 ms instead of 15-33 ms
for a shipped config file; every Snakemake start and every job reads two to four of them). Any error there
re-reads the text with the pure-Python :class:`StrictLoader`, so every message is PyYAML's own, as before;
the two give the same data (tests/hardening/test_corpus_config.py).

Example:
    >>> import io
    >>> StrictLoader(io.StringIO("a: 1\\nb: 2\\n")).get_single_data()
    {'a': 1, 'b': 2}
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, ClassVar

import yaml

from emgsim.errors import ConfigError, EmgsimError

__all__ = ["StrictLoader", "TemplateLoader", "read_yaml", "parse_yaml", "YTE_KEY"]

#: The top-level key that makes Snakemake evaluate a config file as a YTE template.
YTE_KEY = "__use_yte__"

#: Most aliases a :class:`TemplateLoader` file may hold (the shipped scenarios.yaml has 3).
MAX_ALIASES = 100

#: A number with an exponent (YAML 1.2); met only on scalars YAML 1.1 resolved as text: those without a dot or
#: without the exponent's sign (``1e6``, ``1.0e6``, ``5e-3``).
_YAML12_ONLY_FLOAT = re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$")


def _line(mark: Any) -> str:
    return f"line {mark.line + 1}" if mark is not None else "(unknown line)"


class _StrictRules(yaml.composer.Composer, yaml.constructor.SafeConstructor):
    """The strict composer and constructor rules, whichever scanner and parser feed them the events: refused
    duplicate keys, anchors/aliases (capped, where allowed) and YAML 1.2-only exponent numbers."""

    #: Whether anchors, aliases and merge keys (``<<: *name``) are allowed (see :class:`TemplateLoader`).
    allow_aliases: ClassVar[bool] = False
    _open_anchors: list[str]
    _alias_count: int

    def _start_counting(self) -> None:
        self._open_anchors = []
        self._alias_count = 0

    def compose_node(self, parent: Any, index: Any) -> Any:  # noqa: D102
        event = self.peek_event()
        is_alias = isinstance(event, yaml.AliasEvent)
        anchor = getattr(event, "anchor", None)
        if anchor is not None and not self.allow_aliases:
            raise yaml.composer.ComposerError(
                None,
                None,
                f"YAML anchors and aliases (&{anchor} / *{anchor}) are not allowed in this file (write the "
                "value out)",
                event.start_mark,
            )
        if is_alias:
            self._alias_count += 1
            if self._open_anchors:
                raise yaml.composer.ComposerError(
                    None,
                    None,
                    f"alias *{anchor} inside the anchored block &{self._open_anchors[-1]}: nested aliases "
                    "are not allowed (they can expand exponentially)",
                    event.start_mark,
                )
            if self._alias_count > MAX_ALIASES:
                raise yaml.composer.ComposerError(
                    None, None, f"more than {MAX_ALIASES} aliases in one file", event.start_mark
                )
            return super().compose_node(parent, index)
        if anchor is not None:
            self._open_anchors.append(anchor)
        try:
            return super().compose_node(parent, index)
        finally:
            if anchor is not None:
                self._open_anchors.pop()

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:  # noqa: D102
        seen: dict[Any, Any] = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                if not self.allow_aliases:
                    raise yaml.constructor.ConstructorError(
                        None, None, "YAML merge keys ('<<') are not allowed in this file", key_node.start_mark
                    )
                continue  # '<<: *anchor' merges; explicit keys may override merged ones
            key = self.construct_object(key_node, deep=deep)
            try:
                hash(key)
            except TypeError:
                continue  # unhashable keys are rejected by the base class
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None,
                    None,
                    f"duplicate key {key!r} (first at {_line(seen[key])}; YAML would silently keep the last "
                    "value)",
                    key_node.start_mark,
                )
            seen[key] = key_node.start_mark
        return super().construct_mapping(node, deep=deep)

    def construct_yaml_str(self, node: yaml.ScalarNode) -> Any:  # noqa: D102
        # a plain scalar: style None from PyYAML's parser, "" from libyaml's
        if not node.style and _YAML12_ONLY_FLOAT.match(node.value):
            raise yaml.constructor.ConstructorError(
                None,
                None,
                f"{node.value!r} is read as text, not a number, by YAML 1.1 (PyYAML, Snakemake); write it "
                f"with a dot and a signed exponent, e.g. {_yaml11_float(node.value)}, or quote it if text is "
                "meant",
                node.start_mark,
            )
        return super().construct_yaml_str(node)


# once for every loader with these rules (the Python and the libyaml one): they inherit it
_StrictRules.add_constructor("tag:yaml.org,2002:str", _StrictRules.construct_yaml_str)


class StrictLoader(_StrictRules, yaml.SafeLoader):
    """A safe loader raising on duplicate keys, anchors/aliases and YAML 1.2-only exponent numbers.

    Raises :class:`yaml.MarkedYAMLError` subclasses; :func:`read_yaml` turns them into one-line
    :class:`~emgsim.errors.ConfigError` messages naming the file and line.
    """

    def __init__(self, stream: Any) -> None:
        yaml.SafeLoader.__init__(self, stream)
        self._start_counting()


class TemplateLoader(StrictLoader):
    """:class:`StrictLoader` that allows one level of reuse: anchors, aliases and merge keys
    (``{<<: *tremor_common, amplitude: 0.2}``, the documented templates of ``scenarios.yaml``), with the
    expansion capped: an anchored block must not itself contain an alias (no nesting, so no exponential
    "billion laughs" growth) and a file holds at most :data:`MAX_ALIASES` aliases."""

    allow_aliases: ClassVar[bool] = True


_FAST_LOADERS: dict[bool, Any] = {}
if yaml.__with_libyaml__:

    class _CStrictLoader(_StrictRules, yaml.resolver.Resolver, yaml.cyaml.CParser):
        """:class:`StrictLoader`'s rules on libyaml's C scanner and parser (events only: the composer,
        resolver and constructor are PyYAML's Python ones, so anchors are seen and scalars resolve alike)."""

        def __init__(self, stream: Any) -> None:
            yaml.cyaml.CParser.__init__(self, stream)
            yaml.composer.Composer.__init__(self)
            yaml.constructor.SafeConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)
            self._start_counting()

    class _CTemplateLoader(_CStrictLoader):
        allow_aliases: ClassVar[bool] = True

    _FAST_LOADERS = {False: _CStrictLoader, True: _CTemplateLoader}


def _yaml11_float(text: str) -> str:
    """``'1e6'`` -> ``'1.0e+6'``, ``'2.5E-3'`` stays as it is: the YAML 1.1 spelling of the same number."""
    mantissa, exponent = re.split(r"[eE]", text, maxsplit=1)
    if "." not in mantissa:
        mantissa += ".0"
    if exponent[:1] not in "+-":
        exponent = "+" + exponent
    return f"{mantissa}e{exponent}"


def _message(err: yaml.YAMLError) -> str:
    """One line from a PyYAML error: the problem and the 1-based line (PyYAML's own text spans lines)."""
    if isinstance(err, yaml.MarkedYAMLError):
        mark = err.problem_mark or err.context_mark
        problem = " ".join(str(err.problem or err.context or "invalid YAML").split())
        context = " ".join(str(err.context).split()) if err.context and err.problem else ""
        is_syntax = isinstance(err, yaml.scanner.ScannerError | yaml.parser.ParserError)
        syntax = "invalid YAML: " if is_syntax else ""
        return f"{_line(mark)}: {syntax}{problem}" + (f" ({context})" if context else "")
    return " ".join(str(err).split())


def parse_yaml(
    text: str, *, source: str, error: type[EmgsimError] = ConfigError, templates: bool = False
) -> Any:
    """Parse YAML text strictly (see :class:`StrictLoader`); ``source`` names it in errors.

    Raises:
        ConfigError: (or ``error``) ``"<source>: line <n>: <problem>"``, or the ``__use_yte__`` key is
            present.
    """
    data: Any = None
    fast = _FAST_LOADERS.get(templates)
    if fast is not None:
        try:
            data = yaml.load(text, Loader=fast)  # noqa: S506 - safe (the strict rules on a safe loader)
        except yaml.YAMLError:
            fast = None  # PyYAML's own parser says what is wrong, in its own words (module docstring)
    if fast is None:
        try:
            data = yaml.load(text, Loader=TemplateLoader if templates else StrictLoader)  # noqa: S506 - safe
        except yaml.YAMLError as err:
            raise error(f"{source}: {_message(err)}") from None
    if isinstance(data, dict) and YTE_KEY in data:
        raise error(
            f"{source}: key {YTE_KEY!r}: YTE templates are not supported in emgsim's configuration files "
            "(the file would mean different things to Snakemake and to emgsim); write the values out"
        )
    return data


def read_yaml(
    path: str | Path,
    *,
    what: str = "YAML file",
    error: type[EmgsimError] = ConfigError,
    templates: bool = False,
) -> Any:
    """Read and strictly parse the YAML file ``path`` (UTF-8).

    Args:
        path: the file.
        what: what the file is, for the not-found / unreadable messages (e.g. ``"model file"``).
        error: the error class raised (the caller's own :class:`~emgsim.errors.EmgsimError` subclass).
        templates: allow capped anchors/aliases/merge keys (:class:`TemplateLoader`; scenarios.yaml only).

    Raises:
        ConfigError: one line naming the file: not found, unreadable, not UTF-8, invalid YAML (with the
            line), a duplicate key, an anchor/alias, a ``1e6``-style number, the ``__use_yte__`` key.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"{path}: cannot read {what}: no such file") from None
    except UnicodeDecodeError:
        raise error(f"{path}: {what} is not UTF-8 text") from None
    except OSError as err:
        raise error(f"{path}: cannot read {what}: {err.strerror or err}") from None
    return parse_yaml(text, source=str(path), error=error, templates=templates)


#: libyaml's C parser with PyYAML's safe constructor when PyYAML was built with libyaml, else the Python one.
_FAST_SAFE_LOADER: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def load_bundled(text: str) -> Any:
    """Parse a YAML file shipped with emgsim (a JSON schema of the package): ``yaml.safe_load``'s result,
    with libyaml's C parser when available (every job reads two or three schemas; issue 17).

    Not for user-edited files, which :func:`read_yaml` checks strictly.

    >>> load_bundled("type: object\\nrequired: [a]\\n")
    {'type': 'object', 'required': ['a']}
    """
    return yaml.load(text, Loader=_FAST_SAFE_LOADER)  # noqa: S506 - a safe loader (C or Python)
