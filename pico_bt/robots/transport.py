"""``roslibpy`` with CBOR: subscriptions that ask rosbridge for ``compression: cbor``.

``bench/bench_compression.py`` measured it: a real PICO Hokuyo scan (1081 ``float32``
beams) is 21.5 kB as rosbridge's JSON and 4.6 kB as its CBOR (typed arrays), and decodes
in 0.006 ms instead of 1.1 ms; PNG compression is slower on both ends and only 18 %
smaller. ``roslibpy`` (2.1) asks for JSON or PNG only and refuses binary frames, so this
module adds what it lacks, through its own extension points:

* ``CborTopic``: a ``roslibpy.Topic`` that may subscribe with ``compression="cbor"``;
* ``CborRos``: a ``roslibpy.Ros`` whose connection also reads binary frames as CBOR, with
  RFC 8746 typed arrays (``float32[]`` ranges) as numpy arrays, and hands them to the same
  handlers as JSON frames. Everything else is roslibpy's (the Twisted transport).

Protocol reference: rosbridge v2 protocol specification, "compression"; rosbridge_library's
``cbor_conversion`` for the typed-array tags.
"""

from __future__ import annotations

import logging
from typing import Any

import numpy as np
import roslibpy
from roslibpy.comm.comm_autobahn import AutobahnRosBridgeClientFactory, AutobahnRosBridgeProtocol

LOGGER = logging.getLogger("pico_bt.robots")

# RFC 8746 typed-array tags (little endian) rosbridge writes, and their numpy types
TYPED_ARRAY_TAGS: dict[int, str] = {
    64: "u1",
    69: "<u2",
    70: "<u4",
    71: "<u8",
    72: "i1",
    77: "<i2",
    78: "<i4",
    79: "<i8",
    85: "<f4",
    86: "<f8",
}
FLOAT32_TAG = 85
FLOAT64_TAG = 86


def typed_arrays(value: Any) -> Any:
    """``value`` with every RFC 8746 typed array (a ``cbor2.CBORTag``) as a numpy array.

    A list of numbers (a covariance) is left as it is, unread: ROS arrays are homogeneous,
    so only a list whose first item is an object or an array holds more to convert."""
    import cbor2

    if isinstance(value, cbor2.CBORTag) and value.tag in TYPED_ARRAY_TAGS:
        return np.frombuffer(value.value, dtype=TYPED_ARRAY_TAGS[value.tag])
    if isinstance(value, dict):
        return {k: typed_arrays(v) for k, v in value.items()}
    if isinstance(value, list) and value and isinstance(value[0], dict | list | cbor2.CBORTag):
        return [typed_arrays(v) for v in value]
    return value


class CborTopic(roslibpy.Topic):
    """A topic whose subscription may ask for CBOR (``compression="cbor"``)."""

    SUPPORTED_COMPRESSION_TYPES = ("png", "none", "cbor")


class _CborProtocol(AutobahnRosBridgeProtocol):
    def onMessage(self, payload: bytes, isBinary: bool) -> None:  # noqa: N802, N803
        if not isBinary:
            super().onMessage(payload, isBinary)
            return
        import cbor2

        try:
            doc = typed_arrays(cbor2.loads(payload))
            handler = self._message_handlers.get(doc.get("op")) if isinstance(doc, dict) else None
            if handler is None:
                raise ValueError(f"no handler for a binary frame's op {doc.get('op')!r}")
            handler(roslibpy.Message(doc))
        except Exception:
            LOGGER.exception("skipping a binary (CBOR) rosbridge frame that could not be handled")


class _CborFactory(AutobahnRosBridgeClientFactory):
    protocol = _CborProtocol


class CborRos(roslibpy.Ros):
    """``roslibpy.Ros`` (Twisted transport) whose connection reads CBOR frames too.

    Its constructor is ``roslibpy.Ros``'s with the factory class fixed before connecting
    (``Ros`` offers no parameter for it; a test checks CBOR frames arrive)."""

    def __init__(self, host: str, port: int | None = None, is_secure: bool = False) -> None:
        self._id_counter = 0
        self.factory = _CborFactory(_CborFactory.create_url(host, port, is_secure), headers=None)
        self.is_connecting = False
        self.connect()
