"""``board.read``/``get``/``write`` do what ``Client.get``/``set`` do: the same values, the
same permission errors, remappings followed, and py_trees itself when the activity stream
is on or the key is nested."""

from __future__ import annotations

from collections.abc import Iterator
from types import SimpleNamespace

import py_trees
import pytest
from py_trees.blackboard import Blackboard, Client
from py_trees.common import Access

from pico_bt.trees import board


@pytest.fixture(autouse=True)
def clean() -> Iterator[None]:
    Blackboard.clear()
    yield
    Blackboard.disable_activity_stream()
    Blackboard.clear()


def test_reads_and_writes_as_the_client_does() -> None:
    w = Client(name="W")
    r = Client(name="R")
    for key in ("/a", "/b", "/c"):
        w.register_key(key, access=Access.WRITE)
        r.register_key(key, access=Access.READ)
    x = Client(name="X")
    x.register_key("/x", access=Access.EXCLUSIVE_WRITE)
    m = Client(name="M")
    m.register_key("/m", access=Access.WRITE, remap_to="/a")
    board.write(w, "/a", 1.5)
    board.write(x, "/x", [1])
    assert Blackboard.storage["/a"] == 1.5 and Blackboard.storage["/x"] == [1]
    assert board.read(r, "/a") == r.get("/a") == 1.5
    assert board.get(w, "/a") == 1.5  # a writer may read
    assert board.read(x, "/x") == [1]
    assert board.read(m, "/m") == 1.5  # remapped to /a
    board.write(m, "/m", 7)
    assert Blackboard.storage["/a"] == 7 and "/m" not in Blackboard.storage
    # not on the blackboard yet: the default, or the client's own KeyError
    assert board.read(r, "/b") is None and board.read(r, "/b", 3) == 3
    with pytest.raises(KeyError, match="does not yet exist"):
        board.get(r, "/b")
    with pytest.raises(KeyError):
        r.get("/b")
    # no permission: the client's own AttributeError, for reads and writes
    with pytest.raises(AttributeError, match="access"):
        board.read(r, "/nope")
    with pytest.raises(AttributeError, match="write access"):
        board.write(r, "/a", 0)
    with pytest.raises(AttributeError, match="write access"):
        r.set("/a", 0)


def test_nested_keys_and_the_activity_stream_go_through_py_trees() -> None:
    w = Client(name="W")
    w.register_key("/o", access=Access.WRITE)
    board.write(w, "/o", SimpleNamespace(v=1))
    assert board.read(w, "/o.v") == 1
    board.write(w, "/o.v", 2)
    assert Blackboard.storage["/o"].v == 2
    Blackboard.enable_activity_stream()
    board.write(w, "/o", 3)
    assert board.read(w, "/o") == 3
    stream = Blackboard.activity_stream
    assert stream is not None
    kinds = [item.activity_type for item in stream.data]
    assert py_trees.blackboard.ActivityType.WRITE.value in kinds
    assert py_trees.blackboard.ActivityType.READ.value in kinds
