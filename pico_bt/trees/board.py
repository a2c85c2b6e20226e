"""Blackboard reads and writes through a client, without py_trees' per-call machinery.

``Client.get`` splits the key for nested attributes, goes through ``getattr`` to the
client's ``__getattr__`` and checks access; ``Client.set`` does the same twice over
(``set`` then ``__setattr__``). The IO layer and the leaves read and write a dozen keys a
tick, a few per cent of a run's time. ``read`` and ``write`` do exactly what those do, in
one step, when they can be sure it is the same: the activity stream is off, the key is
absolute (``/...``) and has no nested attribute (no ``.``). They check the same permission
sets (read, write or exclusive to read; write or exclusive to write), follow the same
remapping and touch the same storage; anything else (a missing permission: the same
``AttributeError``; an activity stream; a nested key) goes through py_trees itself.
"""

from __future__ import annotations

from typing import Any

from py_trees.blackboard import Blackboard, Client

_ABSENT = object()
_SEPARATOR = Blackboard.separator  # "/": a key starting with it is absolute


def get(client: Client, key: str) -> Any:
    """``client.get(key)``: a key not on the blackboard yet raises its ``KeyError``."""
    value = read(client, key, _ABSENT)
    return client.get(key) if value is _ABSENT else value


def read(client: Client, key: str, default: Any = None) -> Any:
    """``client.get(key)``, or ``default`` when the key is not on the blackboard yet."""
    # (an absolute key is its own absolute name: ``Blackboard.absolute_name`` returns it)
    if (
        Blackboard.activity_stream is None
        and key[:1] == _SEPARATOR
        and "." not in key
        and (key in client.read or key in client.write or key in client.exclusive)
    ):
        return Blackboard.storage.get(client.remappings[key], default)
    try:
        return client.get(key)
    except KeyError:
        return default


def write(client: Client, key: str, value: Any) -> None:
    """``client.set(key, value)`` (overwriting)."""
    if (
        Blackboard.activity_stream is None
        and key[:1] == _SEPARATOR
        and "." not in key
        and (key in client.write or key in client.exclusive)
    ):
        Blackboard.storage[client.remappings[key]] = value
        return
    client.set(key, value)
