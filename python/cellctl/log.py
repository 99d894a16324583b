"""Recorded runs (MCAP).

``read`` gives a run as arrays (decoded by the Rust core). ``messages`` gives every message of
every channel as a dict, decoded in Python from the schemas stored in the file (protobuf
``FileDescriptorSet``s, or JSON): it needs the ``log`` extra (``mcap`` and ``protobuf``).
"""

import base64
import json

from ._native import read_log as _read_log


def read(path):
    """Returns a dict: ``t``, ``wrench`` (N×6), ``correction`` (N×6), ``setpoint``, ``contact_time_s``,
    ``faults``, ``messages``, ``damage``. A log cut short (a run killed while recording) is read up to
    its last complete chunk; ``damage`` then says how many bytes were lost and the time of the last
    message read (it is ``None`` for a complete file)."""
    return _read_log(str(path))


def _to_dict(msg):
    """A protobuf message as plain Python values: nested messages as dicts (``None`` when absent),
    repeated fields as lists, 64-bit integers as ints."""
    out = {}
    for f in msg.DESCRIPTOR.fields:
        value = getattr(msg, f.name)
        # protobuf >= 5 has is_repeated; 7 dropped label.
        repeated = f.is_repeated if hasattr(f, "is_repeated") else f.label == f.LABEL_REPEATED
        if f.type == f.TYPE_MESSAGE:
            if repeated:
                out[f.name] = [_to_dict(v) for v in value]
            else:
                out[f.name] = _to_dict(value) if msg.HasField(f.name) else None
        else:
            out[f.name] = list(value) if repeated else value
    return out


class Decoder:
    """Decodes the messages of one channel from its schema as stored in the log.

    ``schema_encoding`` is ``protobuf`` (``schema`` a serialised ``FileDescriptorSet``, as MCAP and
    Foxglove's WebSocket protocol carry it; pass ``base64=True`` for the latter's text form) or
    ``jsonschema`` (messages are JSON)."""

    def __init__(self, schema_name, schema_encoding, schema, message_encoding, base64_schema=False):
        self.name = schema_name
        if message_encoding == "json":
            self._decode = json.loads
            return
        if schema_encoding != "protobuf" or message_encoding != "protobuf":
            raise ValueError(
                f"{schema_name}: schema encoding {schema_encoding!r} with message encoding "
                f"{message_encoding!r}; expected protobuf or json")
        try:
            from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("decoding protobuf channels needs the 'protobuf' package "
                              "(pip install 'cellctl[log]')") from e
        data = base64.b64decode(schema) if base64_schema else bytes(schema)
        files = descriptor_pb2.FileDescriptorSet.FromString(data)
        pool = descriptor_pool.DescriptorPool()
        for f in files.file:
            pool.Add(f)
        cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(schema_name))
        self._decode = lambda b: _to_dict(cls.FromString(bytes(b)))

    def decode(self, data):
        """The message's fields as a dict."""
        return self._decode(data)


def messages(path, topics=None):
    """Yields ``(topic, log_time_ns, body)`` for every message of the log (of ``topics`` only, if
    given), ``body`` a dict decoded from the channel's schema. Needs ``mcap`` and ``protobuf``."""
    try:
        from mcap.reader import make_reader
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("reading every channel needs the 'mcap' package "
                          "(pip install 'cellctl[log]')") from e
    decoders = {}
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(topics=topics):
            d = decoders.get(channel.id)
            if d is None:
                d = decoders[channel.id] = Decoder(
                    schema.name, schema.encoding, schema.data, channel.message_encoding)
            yield channel.topic, message.log_time, d.decode(message.data)


__all__ = ["read", "messages", "Decoder"]
