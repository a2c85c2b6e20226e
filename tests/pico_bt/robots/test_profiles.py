"""Robot profiles: bundled ones load, bad ones are refused with file, line and a suggestion."""

from __future__ import annotations

from pathlib import Path

import pytest

from pico_bt.core.problems import InputError
from pico_bt.robots.profiles import bundled_profiles, load_profile

HERO_TOPICS = {
    "laser": "/hero/base_scan",
    "odometry": "/hero/base/measurements",
    "base_reference": "/hero/base/references",
    "speech": "/hero/text_to_speech/input",
    "door": "/hero/open_door",
}


def test_the_course_robots_are_bundled() -> None:
    assert {"pico", "hero", "rosbot"} <= set(bundled_profiles())
    hero = load_profile("hero")
    for role, topic in HERO_TOPICS.items():
        assert getattr(hero.topics, role).topic == topic
    assert [b.topic for b in hero.topics.bumpers] == [
        "/hero/base_f_bumper_sensor",
        "/hero/base_b_bumper_sensor",
    ]
    rosbot = load_profile("rosbot")
    assert (rosbot.topics.laser.topic, rosbot.topics.base_reference.topic) == (
        "/transformed_scan",
        "/cmd_vel",
    )
    pico = load_profile("pico")
    assert pico.topics.laser.topic == "/pico/laser"
    assert pico.laser.beams.holds(1081) and pico.laser.beams.holds(1000)  # Hokuyo and EMC sim


GOOD = """\
description: my robot
ros: 2
topics:
  laser: {topic: /scan, type: sensor_msgs/msg/LaserScan}
  odometry: {topic: /odom, type: nav_msgs/msg/Odometry}
  base_reference: {topic: /cmd_vel, type: geometry_msgs/msg/Twist}
laser:
  beams: {min: 360, max: 360}
  fov_rad: {min: 6.0, max: 6.3}
  range_max_m: {min: 10, max: 13}
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "mine.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_a_users_own_profile_file_loads(tmp_path: Path) -> None:
    profile = load_profile(str(write(tmp_path, GOOD)))
    assert profile.name == "mine" and profile.ros == 2 and profile.clock == "auto"
    assert profile.compression == "cbor" and profile.stale_scan_s == 0.5


def problems(tmp_path: Path, text: str) -> list[str]:
    with pytest.raises(InputError) as err:
        load_profile(str(write(tmp_path, text)))
    return [str(p) for p in err.value.problems]


def test_an_unknown_key_names_its_line_and_the_closest_key(tmp_path: Path) -> None:
    found = problems(tmp_path, GOOD.replace("  odometry:", "  odometyr:"))
    assert any(
        "mine.yaml:5: topics.odometyr: unknown key (did you mean 'odometry'?)" in p for p in found
    )
    assert any("topics.odometry: required key is missing" in p for p in found)


def test_a_wrong_message_type_suggests_the_one_the_io_reads(tmp_path: Path) -> None:
    found = problems(tmp_path, GOOD.replace("nav_msgs/msg/Odometry", "geometry_msgs/Pose"))
    assert found == [
        f"{tmp_path / 'mine.yaml'}:5: topics.odometry.type: the bridge IO reads 'odometry' as "
        "nav_msgs/Odometry, not 'geometry_msgs/Pose' (did you mean 'nav_msgs/Odometry'?)"
    ]


def test_every_problem_is_reported_at_once(tmp_path: Path) -> None:
    bad = GOOD.replace("ros: 2", "ros: 3").replace("topic: /scan", "topic: scan")
    bad = bad.replace("beams: {min: 360, max: 360}", "beams: {min: 400, max: 360}")
    found = problems(tmp_path, bad)
    assert len(found) == 3, found
    assert any(":2: ros:" in p for p in found)
    assert any("topics.laser.topic" in p and "absolute" in p for p in found)
    assert any("laser.beams" in p and "min <= max" in p for p in found)


def test_an_unknown_robot_name_suggests_a_bundled_one() -> None:
    with pytest.raises(InputError) as err:
        load_profile("heor")
    assert "did you mean 'hero'" in str(err.value)
