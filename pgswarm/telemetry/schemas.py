"""Message schemas of the recordings: ROS 2 ``.msg`` definitions shipped as data, and the JSON
schemas of the swarm's own channels.

ROS 2 definitions live in ``pgswarm/telemetry/msg/<package>/<Name>.msg`` (written from the public
ROS 2 interface definitions: builtin_interfaces, std_msgs, geometry_msgs, sensor_msgs, nav_msgs,
tf2_msgs, interbotix_xs_msgs, foxglove_msgs). :func:`ros2_definition` returns one type's *full
concatenated* definition as rosbag2 and Foxglove expect in an MCAP ``ros2msg`` schema: the type's
own text, then every type it uses (depth first, each once) after a line of 80 ``=`` and a line
``MSG: package/Name``, so a reader decodes a recording without any other file.

The swarm's own channels are JSON (``jsonschema`` schemas, :data:`JSON_SCHEMAS`); their fields are
documented in docs/telemetry.md.
"""

from __future__ import annotations

import functools
import json
import re
from importlib import resources
from typing import Any

from pgswarm.errors import ConfigError, choices

__all__ = [
    "JSON_SCHEMAS",
    "PRIMITIVES",
    "message_types",
    "ros2_definition",
    "ros2_fields",
    "split_type",
]

PRIMITIVES = frozenset(
    {
        "bool",
        "byte",
        "char",
        "float32",
        "float64",
        "int8",
        "uint8",
        "int16",
        "uint16",
        "int32",
        "uint32",
        "int64",
        "uint64",
        "string",
        "wstring",
    }
)
"""ROS 2 primitive field types (no definition needed)."""

_SEPARATOR = "=" * 80
_FIELD = re.compile(
    r"^\s*([A-Za-z][A-Za-z0-9_/]*)(?:<=\d+)?(\[[^\]]*\])?\s+([A-Za-z][A-Za-z0-9_]*)"
)


def split_type(name: str) -> tuple[str, str]:
    """``'sensor_msgs/msg/Image'`` or ``'sensor_msgs/Image'`` -> ``('sensor_msgs', 'Image')``.

    Raises:
        ConfigError: not of the form package/Name or package/msg/Name.
    """
    parts = name.split("/")
    if len(parts) == 3 and parts[1] == "msg":
        return parts[0], parts[2]
    if len(parts) == 2:
        return parts[0], parts[1]
    raise ConfigError(f"{name!r} is not a ROS 2 message type (package/msg/Name)", key="type")


@functools.cache
def message_types() -> tuple[str, ...]:
    """Every shipped message type, as ``package/msg/Name``, sorted."""
    root = resources.files("pgswarm.telemetry").joinpath("msg")
    out = []
    for package in root.iterdir():
        if package.is_dir():
            for f in package.iterdir():
                if f.name.endswith(".msg"):
                    out.append(f"{package.name}/msg/{f.name[:-4]}")
    return tuple(sorted(out))


@functools.cache
def _text(package: str, name: str) -> str:
    ref = resources.files("pgswarm.telemetry").joinpath("msg", package, f"{name}.msg")
    if not ref.is_file():
        raise ConfigError(
            f"no message definition {package}/msg/{name}; shipped: {choices(message_types())}",
            key="type",
        )
    return ref.read_text(encoding="utf-8")


def ros2_fields(type_name: str) -> list[tuple[str, str, str]]:
    """The fields of a shipped type: (field type as written, array suffix ('' when none), name);
    constants (``uint8 ALL=1``) are left out."""
    package, name = split_type(type_name)
    out = []
    for line in _text(package, name).splitlines():
        body = line.split("#", 1)[0].rstrip()
        if not body.strip():
            continue
        m = _FIELD.match(body)
        if m is None:
            continue
        rest = body[m.end() :].lstrip()
        if rest.startswith("=") or "=" in body.split()[1]:
            continue  # a constant
        out.append((m.group(1), m.group(2) or "", m.group(3)))
    return out


def _qualify(field_type: str, package: str) -> tuple[str, str] | None:
    """The (package, Name) a field type refers to, or None for a primitive."""
    if field_type in PRIMITIVES:
        return None
    if field_type == "Header":
        return ("std_msgs", "Header")
    if "/" in field_type:
        return split_type(field_type)
    return (package, field_type)


@functools.cache
def ros2_definition(type_name: str) -> str:
    """The full concatenated ``ros2msg`` definition of a shipped type (see the module doc).

    Raises:
        ConfigError: the type, or one it uses, is not shipped.
    """
    package, name = split_type(type_name)
    order: list[tuple[str, str]] = []
    seen = {(package, name)}

    def visit(pkg: str, msg: str) -> None:
        for field_type, _array, _field in ros2_fields(f"{pkg}/{msg}"):
            dep = _qualify(field_type, pkg)
            if dep is None or dep in seen:
                continue
            seen.add(dep)
            order.append(dep)
            visit(*dep)

    visit(package, name)
    parts = [_text(package, name).rstrip("\n")]
    for pkg, msg in order:
        parts.append(f"{_SEPARATOR}\nMSG: {pkg}/{msg}\n{_text(pkg, msg).rstrip(chr(10))}")
    return "\n".join(parts) + "\n"


def _obj(props: dict[str, Any], required: list[str] | None = None) -> dict[str, Any]:
    return {
        "type": "object",
        "properties": props,
        "required": list(props) if required is None else required,
    }


_NUM = {"type": "number"}
_INT = {"type": "integer"}
_STR = {"type": "string"}
_POSE = {"type": "array", "items": _NUM, "minItems": 3, "maxItems": 3}

JSON_SCHEMAS: dict[str, dict[str, Any]] = {
    "pgswarm.RunInfo": _obj(
        {
            "version": _STR,
            "options": {"type": "object"},
            "world": _STR,
            "fidelity": _STR,
            "dt": _NUM,
            "robots": {"type": "object"},
            "topic_map": _STR,
        }
    ),
    "pgswarm.SwarmEvent": _obj(
        {"tick": _INT, "stamp": _NUM, "agent": _STR, "kind": _STR, "detail": _STR}
    ),
    "pgswarm.Plan": _obj({"tick": _INT, "stamp": _NUM, "agent": _STR, "epoch": _STR, "plan": _STR}),
    "pgswarm.Tokens": _obj(
        {
            "tick": _INT,
            "stamp": _NUM,
            "sent": {"type": "array", "items": {"type": "object"}},
            "received": {"type": "object", "additionalProperties": _INT},
        }
    ),
    "pgswarm.AgentStates": _obj(
        {
            "tick": _INT,
            "stamp": _NUM,
            "agents": {
                "type": "object",
                "additionalProperties": _obj(
                    {
                        "epoch": _STR,
                        "step": _INT,
                        "steps": _INT,
                        "action": {"type": ["string", "null"]},
                        "behavior": {"type": ["string", "null"]},
                        "done": {"type": "boolean"},
                        "replans": _INT,
                        "tokens": _INT,
                    }
                ),
            },
        }
    ),
    "pgswarm.Delivery": _obj(
        {"tick": _INT, "stamp": _NUM, "agent": _STR, "area": _STR, "colour": _STR, "total": _INT}
    ),
    "pgswarm.SensorReport": _obj(
        {"tick": _INT, "stamp": _NUM, "counts": {"type": "object"}, "agents": {"type": "array"}}
    ),
    "pgswarm.RunEvent": _obj({"tick": _INT, "stamp": _NUM, "event": {"type": "object"}}),
    "pgswarm.Poses2D": _obj(
        {
            "tick": _INT,
            "stamp": _NUM,
            "poses": {"type": "object", "additionalProperties": _POSE},
        }
    ),
    "pgswarm.Bricks": _obj(
        {
            "tick": _INT,
            "stamp": _NUM,
            "bricks": {"type": "array", "items": {"type": "object"}},
        }
    ),
    "pgswarm.PerceptionConfig": _obj(
        {
            "robot": _STR,
            "mean": _POSE,
            "cov": {"type": "array"},
            "pipeline": {"type": "object"},
            "localization": {"type": "object"},
        }
    ),
    "pgswarm.PerceptionTick": _obj(
        {
            "stamp": _NUM,
            "odom": _POSE,
            "frame": {"type": ["number", "null"]},
            "pan": {"type": ["number", "null"]},
            "tilt": {"type": ["number", "null"]},
            "adjust": {"type": ["object", "null"]},
            "estimate": {"type": "object"},
        },
        required=["stamp", "odom", "frame", "estimate"],
    ),
}
"""JSON schemas of the swarm's channels by schema name (see docs/telemetry.md)."""


def json_schema_bytes(name: str) -> bytes:
    """The JSON schema ``name`` as bytes for an MCAP Schema record.

    Raises:
        ConfigError: unknown schema name (the message lists the valid ones).
    """
    try:
        return json.dumps(JSON_SCHEMAS[name], sort_keys=True).encode()
    except KeyError:
        raise ConfigError(
            f"no JSON schema {name!r}; valid: {choices(JSON_SCHEMAS)}", key="schema"
        ) from None
