"""A bounded, strict YAML loader for robot files.

``yaml.safe_load`` constructs no objects, but it accepts documents that are hostile in
other ways; this loader refuses them before anything else looks at the values:

- **alias bombs** ("billion laughs"): at most :data:`MAX_ALIASES` aliases, and at most
  :data:`MAX_NODES` nodes counted with every alias expanded (a robot needs a few hundred);
  a recursive alias (a list that contains itself) is refused;
- **deep nesting**: at most :data:`MAX_DEPTH` levels of lists and mappings (PyYAML's composer
  is recursive and would otherwise end in a ``RecursionError``);
- **duplicate keys**: YAML says keys are unique, PyYAML silently keeps the last one;
- **numbers that are not what they look like**: YAML 1.1's octal ``010`` (8), base-60
  ``1:30`` (90), binary ``0b11`` and ``1_000`` are refused, so that every number is read as
  written (:func:`_check_as_written`);
- **huge integers**: at most :data:`MAX_INTEGER_DIGITS` characters (Python refuses to convert
  decimal strings of more than 4300 digits, and no robot value needs more than 17).

Errors are :class:`YamlLimitError` (a :class:`yaml.YAMLError`, so callers that catch YAML
errors catch these too) with the key and line they are about; :func:`describe_yaml_error`
turns any YAML error into one line.
"""
from __future__ import annotations

import yaml

MAX_ALIASES = 100
MAX_NODES = 20_000
MAX_DEPTH = 32
MAX_INTEGER_DIGITS = 40

_MERGE_TAG = "tag:yaml.org,2002:merge"


class YamlLimitError(yaml.YAMLError):
    """A YAML document breaks one of this module's bounds.

    Attributes
    ----------
    message : str
        One line saying what is wrong.
    key : str or None
        The mapping key concerned, when there is one (a duplicate key).
    line : int or None
        1-based line in the document.
    """

    def __init__(self, message: str, key: str | None = None, mark=None):
        self.message = message
        self.key = key
        self.line = mark.line + 1 if mark is not None else None
        super().__init__(message)

    def __str__(self) -> str:
        return f"{self.message} (line {self.line})" if self.line else self.message


class BoundedSafeLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` with the bounds of this module (see the module docstring)."""

    def __init__(self, stream):
        super().__init__(stream)
        self._aliases = 0
        self._depth = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                raise YamlLimitError(f"more than {MAX_ALIASES} aliases (*name); a robot file "
                                     "needs few or none", mark=self.peek_event().start_mark)
            return super().compose_node(parent, index)
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise YamlLimitError(f"lists and mappings nested more than {MAX_DEPTH} deep",
                                     mark=self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def get_single_node(self):
        node = super().get_single_node()
        if node is not None:
            _check_expanded_size(node)
        return node

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = {}
            for key_node, _ in node.value:
                if key_node.tag == _MERGE_TAG or not isinstance(key_node, yaml.ScalarNode):
                    continue
                key = self.construct_object(key_node)
                try:
                    first = seen.setdefault(key, key_node)
                except TypeError:               # unhashable: PyYAML reports it below
                    continue
                if first is not key_node:
                    raise YamlLimitError(
                        f"duplicate key on line {key_node.start_mark.line + 1} (first on "
                        f"line {first.start_mark.line + 1})", key=str(key)[:60])
        return super().construct_mapping(node, deep=deep)

    def construct_yaml_int(self, node):
        if isinstance(node.value, str) and len(node.value) > MAX_INTEGER_DIGITS:
            raise YamlLimitError(f"an integer of more than {MAX_INTEGER_DIGITS} digits",
                                 mark=node.start_mark)
        _check_as_written(node)
        return super().construct_yaml_int(node)

    def construct_yaml_float(self, node):
        _check_as_written(node)
        return super().construct_yaml_float(node)


def _check_as_written(node) -> None:
    """Refuse the YAML 1.1 number forms that do not mean what they seem to: a leading zero
    (``010`` is octal 8), base 60 (``1:30`` is 90), binary (``0b11``) and ``_`` separators
    (``1_0`` is 10); a robot file's numbers are read as written or refused."""
    text = node.value if isinstance(node.value, str) else ""
    digits = text.lstrip("+-")
    reason = None
    if ":" in digits:
        reason = "YAML 1.1 reads it in base 60"
    elif "_" in digits:
        reason = "YAML 1.1 drops the '_'"
    elif digits.startswith(("0b", "0B")):
        reason = "YAML 1.1 reads it in binary"
    elif len(digits) > 1 and digits[0] == "0" and digits[1].isdigit() and node.tag.endswith(
            ":int"):
        reason = "YAML 1.1 reads a leading zero as octal: 010 is 8"
    if reason is not None:
        raise YamlLimitError(f"the number {text[:40]!r} is ambiguous ({reason}): write it as a "
                             "plain decimal, or quote an expression", mark=node.start_mark)


BoundedSafeLoader.add_constructor("tag:yaml.org,2002:int", BoundedSafeLoader.construct_yaml_int)
BoundedSafeLoader.add_constructor("tag:yaml.org,2002:float",
                                  BoundedSafeLoader.construct_yaml_float)


def _check_expanded_size(root) -> None:
    """Refuse a node graph with more than MAX_NODES nodes once aliases are expanded, or
    with a cycle.  Each distinct node is visited once (sizes are memoised), so this is
    linear in the document even when its expansion is astronomically large."""
    sizes: dict = {}
    on_path: set = set()

    def size(node) -> int:
        identity = id(node)
        if identity in sizes:
            return sizes[identity]
        if identity in on_path:
            raise YamlLimitError("a recursive alias (a list or mapping that contains itself)",
                                 mark=node.start_mark)
        total = 1
        if isinstance(node, (yaml.SequenceNode, yaml.MappingNode)):
            on_path.add(identity)
            children = (node.value if isinstance(node, yaml.SequenceNode)
                        else [part for pair in node.value for part in pair])
            for child in children:
                total += size(child)
                if total > MAX_NODES:
                    break
            on_path.discard(identity)
        sizes[identity] = total
        return total

    if size(root) > MAX_NODES:
        raise YamlLimitError(f"more than {MAX_NODES} values once aliases are expanded; a robot "
                             "file needs a few hundred", mark=root.start_mark)


def load_yaml(text: str):
    """Parse one YAML document with :class:`BoundedSafeLoader`.

    Raises
    ------
    yaml.YAMLError
        Including :class:`YamlLimitError` for the bounds of this module.
    """
    loader = BoundedSafeLoader(text)
    try:
        return loader.get_single_data()
    finally:
        loader.dispose()


def describe_yaml_error(error: yaml.YAMLError) -> str:
    """One line for a YAML error: what is wrong and where (PyYAML's own text spans
    several lines and quotes the document)."""
    if isinstance(error, YamlLimitError):
        return str(error)
    problem = getattr(error, "problem", None)
    mark = getattr(error, "problem_mark", None) or getattr(error, "context_mark", None)
    context = getattr(error, "context", None)
    parts = [part for part in (problem, context) if part]
    if not parts:
        parts = [(str(error).splitlines() or [type(error).__name__])[0]]
    text = " ".join(" ".join(parts).split())[:200]
    if mark is not None:
        text += f" (line {mark.line + 1}, column {mark.column + 1})"
    return text
