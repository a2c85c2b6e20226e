"""pico_bt.core.faults: the fault vocabulary, its parser and the per-fault random streams."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pico_bt.core.faults import KINDS, FaultSet
from pico_bt.core.problems import InputError


def test_a_bare_name_is_the_default_strength() -> None:
    fs = FaultSet.parse("laser_outage")
    (f,) = fs.faults
    assert f["duration"] == 2.0 and f["every"] == 30.0
    assert str(fs) == "laser_outage"


def test_values_carry_units_and_the_first_may_omit_its_name() -> None:
    fs = FaultSet.parse("laser_outage:500ms:every=45s")
    f = fs.get("laser_outage")
    assert f is not None and f["duration"] == pytest.approx(0.5) and f["every"] == 45.0
    sector = FaultSet.parse("blanked_sector:90deg").get("blanked_sector")
    assert sector is not None and sector["width"] == pytest.approx(math.pi / 2)
    assert str(FaultSet.parse("bump:20cm")) == "bump:distance=0.2m"
    assert str(FaultSet.parse("bump:10cm")) == "bump"  # the default is not spelt out


def test_faults_compose_with_commas_in_order() -> None:
    fs = FaultSet.parse("laser_outage:2s,wheel_slip,tick_overrun:cpu=0.05")
    assert [f.name for f in fs] == ["laser_outage", "wheel_slip", "tick_overrun"]
    assert [f.name for f in fs.side("sim")] == ["laser_outage", "wheel_slip"]
    assert [f.name for f in fs.side("runner")] == ["tick_overrun"]
    assert FaultSet.parse(str(fs)) == fs  # the canonical text parses back to the same set


@pytest.mark.parametrize("text", ["", "none", None])
def test_no_faults(text: str | None) -> None:
    fs = FaultSet.parse(text)
    assert not fs and str(fs) == "none"


def test_every_problem_at_once_with_the_closest_name() -> None:
    with pytest.raises(InputError) as err:
        FaultSet.parse(
            "laser_outag:2s,bump:distanc=0.1m,scan_latency:2m,wheel_slip:gain=9,bump,bump"
        )
    text = str(err.value)
    assert "unknown fault" in text and "did you mean 'laser_outage'" in text
    assert "unknown parameter 'distanc'" in text and "did you mean 'distance'" in text
    assert "'2m' is not a number in s" in text
    assert "out of range" in text  # gain 9 > 2
    assert "named twice" in text
    assert len(err.value.problems) == 6  # the first bump (bad parameter) and two more


def test_every_kind_documents_its_parameters() -> None:
    for kind in KINDS.values():
        assert kind.side in ("sim", "runner") and kind.doc
        for p in kind.params:
            assert p.low <= p.default <= p.high and p.doc


def test_each_fault_draws_from_its_own_stream() -> None:
    fs = FaultSet.parse("laser_outage,bump")
    a, b = fs.faults
    draw = lambda seed, f: fs.rng(seed, f).random(4)  # noqa: E731
    assert np.array_equal(draw(3, a), draw(3, a))  # a seed repeats it
    assert not np.array_equal(draw(3, a), draw(4, a))
    assert not np.array_equal(draw(3, a), draw(3, b))
    # independent of the simulator's stream for the same seed
    assert not np.array_equal(draw(3, a), np.random.default_rng(3).random(4))
