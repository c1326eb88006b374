"""Reading a configuration's YAML safely: no Python tags, no key given twice, a bounded file and expansion.

Used for configurations and campaign files alike.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from ffsr_pin.errors import ConfigError
from ffsr_pin.quoting import quoted, shortened

MAX_FILE_BYTES = 1_000_000
"""Largest configuration file [bytes]."""
MAX_NODES = 100_000
"""Largest number of YAML values after aliases are expanded (a billion-laughs file has 10^9)."""


class WrittenFloat(float):
    """A YAML float that remembers how it was written, so that a message can echo ``1.0e+400`` rather than the
    ``inf`` it parses to (``written``: the scalar's text in the file). It is a float in every other way."""

    written: str

    def __new__(cls, value: float, written: str) -> WrittenFloat:
        number = super().__new__(cls, value)
        number.written = written
        return number

    def __reduce__(self):
        return (WrittenFloat, (float(self), self.written))


class _ConfigLoader(yaml.SafeLoader):
    """PyYAML's safe loader, stricter: a key given twice in one mapping is an error (PyYAML keeps the last); a
    float is a :class:`WrittenFloat`."""

    def construct_yaml_float(self, node):
        return WrittenFloat(super().construct_yaml_float(node), shortened(str(node.value)))

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: dict = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.get(key)
                except TypeError:  # an unhashable key: PyYAML refuses it itself
                    continue
                if first is not None:
                    raise yaml.constructor.ConstructorError(
                        None,
                        None,
                        f"key {quoted(key)} appears twice (first at line {first}); merge the two into one",
                        key_node.start_mark,
                    )
                seen[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep)


_ConfigLoader.add_constructor("tag:yaml.org,2002:float", _ConfigLoader.construct_yaml_float)
# a configuration's values written back (the search writing its answer as a configuration) are floats to every dumper
yaml.SafeDumper.add_representer(WrittenFloat, yaml.SafeDumper.represent_float)


def _expanded_size(node, sizes: dict) -> int:
    """Values in ``node`` once every alias is expanded (memoised on the shared nodes: no expansion happens)."""
    known = sizes.get(id(node))
    if known is not None:
        return known
    sizes[id(node)] = MAX_NODES + 1  # a node that contains itself
    if isinstance(node, yaml.MappingNode):
        size = 1 + sum(_expanded_size(k, sizes) + _expanded_size(v, sizes) for k, v in node.value)
    elif isinstance(node, yaml.SequenceNode):
        size = 1 + sum(_expanded_size(v, sizes) for v in node.value)
    else:
        size = 1
    sizes[id(node)] = size
    return size


def read_yaml(path: Path) -> Any:
    """The YAML document of ``path``, safely: no Python tags, no repeated key, a bounded file and expansion."""
    source = str(path)
    try:
        with path.open("rb") as stream:
            raw = stream.read(MAX_FILE_BYTES + 1)
    except PermissionError:
        raise ConfigError(f"{source}: permission denied; make the file readable (chmod u+r)") from None
    except OSError as error:
        raise ConfigError(f"{source}: cannot read it ({error.strerror})") from None
    if len(raw) > MAX_FILE_BYTES:
        raise ConfigError(f"{source} is larger than {MAX_FILE_BYTES // 1000} kB; a configuration is a short YAML file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(f"{source}: not a text file (not UTF-8)") from None
    loader = _ConfigLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        if _expanded_size(node, {}) > MAX_NODES:
            raise ConfigError(
                f"{source}: its aliases (*name) expand to more than {MAX_NODES:,} values; a configuration "
                "is small: write the values out, or use fewer aliases"
            )
        return loader.construct_document(node)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ConfigError(
            f"{source}: not valid YAML{where} ({shortened(str(getattr(error, 'problem', None) or error), 300)})"
        ) from None
    except RecursionError:
        raise ConfigError(f"{source}: nested too deeply to be a configuration") from None
    finally:
        loader.dispose()
