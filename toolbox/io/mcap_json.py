"""Small helpers for JSON-encoded MCAP files: JSON schemas of the Foxglove messages the toolbox
writes (field names as Foxglove publishes them) and a thin writer/reader wrapper."""
from __future__ import annotations

import json
from pathlib import Path
from typing import Iterator

__all__ = ["JsonMcapWriter", "iter_json_messages", "read_metadata", "FOXGLOVE_SCHEMAS", "time_dict"]

_VEC3 = {"type": "object", "properties": {k: {"type": "number"} for k in "xyz"}}
_QUAT = {"type": "object", "properties": {k: {"type": "number"} for k in "xyzw"}}
_POSE = {"type": "object", "properties": {"position": _VEC3, "orientation": _QUAT}}
_COLOR = {"type": "object", "properties": {k: {"type": "number"} for k in "rgba"}}
_TIME = {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}}
_KV = {"type": "object", "properties": {"key": {"type": "string"}, "value": {"type": "string"}}}
_PRIMS = {
    "spheres": {"type": "array", "items": {"type": "object", "properties": {"pose": _POSE, "size": _VEC3, "color": _COLOR}}},
    "cubes": {"type": "array", "items": {"type": "object", "properties": {"pose": _POSE, "size": _VEC3, "color": _COLOR}}},
    "arrows": {"type": "array", "items": {"type": "object", "properties": {
        "pose": _POSE, "shaft_length": {"type": "number"}, "shaft_diameter": {"type": "number"},
        "head_length": {"type": "number"}, "head_diameter": {"type": "number"}, "color": _COLOR}}},
    "lines": {"type": "array"}, "cylinders": {"type": "array"}, "triangles": {"type": "array"},
    "texts": {"type": "array"}, "models": {"type": "array"},
}
FOXGLOVE_SCHEMAS = {
    "foxglove.SceneUpdate": {
        "title": "foxglove.SceneUpdate", "type": "object",
        "properties": {
            "deletions": {"type": "array"},
            "entities": {"type": "array", "items": {"type": "object", "properties": {
                "timestamp": _TIME, "frame_id": {"type": "string"}, "id": {"type": "string"},
                "lifetime": _TIME, "frame_locked": {"type": "boolean"},
                "metadata": {"type": "array", "items": _KV}, **_PRIMS}}},
        },
    },
    "foxglove.Log": {
        "title": "foxglove.Log", "type": "object",
        "properties": {"timestamp": _TIME, "level": {"type": "integer"}, "message": {"type": "string"},
                       "name": {"type": "string"}, "file": {"type": "string"}, "line": {"type": "integer"}},
    },
    "foxglove.FrameTransform": {
        "title": "foxglove.FrameTransform", "type": "object",
        "properties": {"timestamp": _TIME, "parent_frame_id": {"type": "string"}, "child_frame_id": {"type": "string"},
                       "translation": _VEC3, "rotation": _QUAT},
    },
}


def time_dict(t: float) -> dict:
    ns = int(round(t * 1e9))
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


class JsonMcapWriter:
    """Write JSON messages on named topics; schemas are registered on first use."""

    def __init__(self, path: Path | str, library: str = "climb-toolbox"):
        from mcap.writer import CompressionType, Writer

        self._fh = open(path, "wb")
        self._w = Writer(self._fh, compression=CompressionType.ZSTD)
        self._w.start(profile="", library=library)
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._seq = 0

    def channel(self, topic: str, schema_name: str, schema: dict | None = None) -> int:
        if topic not in self._channels:
            if schema_name not in self._schemas:
                body = schema if schema is not None else FOXGLOVE_SCHEMAS[schema_name]
                self._schemas[schema_name] = self._w.register_schema(
                    name=schema_name, encoding="jsonschema", data=json.dumps(body).encode())
            self._channels[topic] = self._w.register_channel(
                topic=topic, message_encoding="json", schema_id=self._schemas[schema_name])
        return self._channels[topic]

    def write(self, topic: str, schema_name: str, t: float, message: dict, schema: dict | None = None) -> None:
        cid = self.channel(topic, schema_name, schema)
        ns = int(round(t * 1e9))
        self._seq += 1
        self._w.add_message(channel_id=cid, log_time=ns, publish_time=ns, sequence=self._seq,
                            data=json.dumps(message, allow_nan=False).encode())

    def metadata(self, name: str, data: dict) -> None:
        self._w.add_metadata(name=name, data={k: json.dumps(v) for k, v in data.items()})

    def close(self) -> None:
        self._w.finish()
        self._fh.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def iter_json_messages(path: Path | str, topics: list[str]) -> Iterator[tuple[str, float, dict]]:
    """(topic, log time [s], decoded JSON) of every message on ``topics``, in log-time order."""
    from mcap.reader import make_reader

    with open(path, "rb") as fh:
        reader = make_reader(fh)
        for _schema, channel, message in reader.iter_messages(topics=topics, log_time_order=True):
            yield channel.topic, message.log_time * 1e-9, json.loads(message.data)


def read_metadata(path: Path | str, name: str) -> dict | None:
    from mcap.reader import make_reader

    with open(path, "rb") as fh:
        for record in make_reader(fh).iter_metadata():
            if record.name == name:
                return {k: json.loads(v) for k, v in record.metadata.items()}
    return None
