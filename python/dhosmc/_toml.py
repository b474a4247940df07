"""A dict → TOML text writer for scenario dicts (tables, arrays of tables, arrays, scalars)."""

import json
import math
import numbers

__all__ = ["to_toml"]


def _key(k):
    k = str(k)
    if k and all(c.isalnum() or c in "_-" for c in k):
        return k
    return json.dumps(k)


def _value(v, where):
    if hasattr(v, "tolist"):  # numpy arrays and scalars
        v = v.tolist()
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        v = float(v)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)  # a valid TOML basic string
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x, where) for x in v) + "]"
    if isinstance(v, dict):
        items = ", ".join(f"{_key(k)} = {_value(x, where)}" for k, x in v.items())
        return "{" + items + "}"
    raise TypeError(f"{where}: cannot write a {type(v).__name__} as TOML")


def _is_table_array(v):
    return isinstance(v, (list, tuple)) and v and all(isinstance(x, dict) for x in v)


def _table(lines, prefix, table):
    scalars = {k: v for k, v in table.items()
               if not isinstance(v, dict) and not _is_table_array(v)}
    for k, v in scalars.items():
        lines.append(f"{_key(k)} = {_value(v, prefix + str(k))}")
    for k, v in table.items():
        name = prefix + _key(k)
        if isinstance(v, dict):
            lines.append(f"\n[{name}]")
            _table(lines, name + ".", v)
        elif _is_table_array(v):
            for item in v:
                lines.append(f"\n[[{name}]]")
                _table(lines, name + ".", item)


def to_toml(scenario):
    """The TOML text of a scenario dict (the schema of examples/README.md)."""
    if not isinstance(scenario, dict):
        raise TypeError("a scenario must be a dict")
    lines = []
    _table(lines, "", scenario)
    return "\n".join(lines) + "\n"
