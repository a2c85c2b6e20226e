"""Robot profiles: the topics, message types, frames and laser of one robot, as a data file.

A profile is YAML (``profiles/pico.yaml``, ``hero.yaml``, ``rosbot.yaml`` ship with the
package; a user passes their own file to ``--robot``), validated with pydantic when loaded:
unknown keys and message types are refused with the file, the line and the closest valid
name, all problems at once. Topic names come from the course framework ``emc_system``'s
robot configurations (``issues show 11``).

``laser`` holds *expectations*, bounds the first scan must meet before a run starts (beam
count, field of view, range limit), so a wrong topic or a remapped laser is caught before
the robot moves; ``clock`` says which time the IO follows: ``sim`` (ROS ``/clock``, as
``use_sim_time``), ``wall`` (the laptop's clock, with the messages' stamps carried over to
it) or ``auto`` (``sim`` when the robot publishes ``/clock``, as only simulators and bag
players do).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from pico_bt.core.problems import InputError, Problem, closest_name
from pico_bt.core.rosmsg import EFFORT_TOPIC, EFFORT_TYPE, plain_type
from pico_bt.core.yaml_source import LineIndex, format_path, load_yaml

PROFILE_DIR = Path(__file__).resolve().parent / "profiles"

# The message types the bridge IO converts (``pico_bt.core.rosmsg``), per topic role; ROS 2
# spells them with "/msg/" (``sensor_msgs/msg/LaserScan``), which is accepted too.
MESSAGE_TYPES: dict[str, str] = {
    "laser": "sensor_msgs/LaserScan",
    "odometry": "nav_msgs/Odometry",
    "base_reference": "geometry_msgs/Twist",
    "speech": "std_msgs/String",
    "bumpers": "std_msgs/Bool",
    "door": "std_msgs/Empty",
    "clock": "rosgraph_msgs/Clock",
    "effort": "geometry_msgs/WrenchStamped",
}


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class TopicSpec(_Strict):
    topic: str = Field(description="the ROS topic, absolute (starts with '/')")
    type: str = Field(description="the ROS message type, e.g. sensor_msgs/LaserScan")

    @field_validator("topic")
    @classmethod
    def _absolute(cls, v: str) -> str:
        if not v.startswith("/") or " " in v or len(v) < 2:
            raise ValueError(f"a topic is an absolute ROS name like '/scan', got '{v}'")
        return v


class Topics(_Strict):
    laser: TopicSpec
    odometry: TopicSpec
    base_reference: TopicSpec
    speech: TopicSpec | None = None
    bumpers: tuple[TopicSpec, ...] = ()
    door: TopicSpec | None = None
    clock: TopicSpec = TopicSpec(topic="/clock", type="rosgraph_msgs/Clock")
    # the motor-effort proxy (parking pushes until it rises); the simulator's server
    # publishes it on pico_bt.core.rosmsg.EFFORT_TOPIC, which is the default here
    effort: TopicSpec = TopicSpec(topic=EFFORT_TOPIC, type=EFFORT_TYPE)


class Frames(_Strict):
    base: str = "base_link"
    odometry: str = "odom"
    laser: str | None = None  # the scans' frame_id; a different one is reported, not refused


class Bounds(_Strict):
    min: float
    max: float

    @model_validator(mode="after")
    def _ordered(self) -> Bounds:
        if not (math.isfinite(self.min) and math.isfinite(self.max)) or self.min > self.max:
            raise ValueError(f"need finite min <= max, got [{self.min}, {self.max}]")
        return self

    def holds(self, value: float) -> bool:
        return self.min <= value <= self.max


class LaserExpectation(_Strict):
    """Bounds the first scan must meet (a wrong topic or laser is refused before moving)."""

    beams: Bounds = Field(description="number of ranges per scan")
    fov_rad: Bounds = Field(description="angle_max - angle_min, rad")
    range_max_m: Bounds = Field(description="the scan's range_max, m")


class RobotProfile(_Strict):
    description: str = Field(min_length=1, description="one sentence: which robot, which setup")
    ros: Literal[1, 2] = Field(description="the robot's ROS version (stamp fields differ)")
    topics: Topics
    frames: Frames = Frames()
    laser: LaserExpectation
    clock: Literal["auto", "sim", "wall"] = "auto"
    compression: Literal["cbor", "none"] = Field(
        "cbor",
        description="how rosbridge sends scans and odometry: CBOR (binary, 4.7x smaller "
        "for a Hokuyo scan; rosbridge >= 0.11) or plain JSON",
    )
    stale_scan_s: float = Field(
        0.5, gt=0.0, description="a scan older than this stops the base (zero velocity), s"
    )
    ready_timeout_s: float = Field(
        10.0, gt=0.0, description="how long to wait for a fresh scan and odometry at start, s"
    )
    name: str = ""  # filled from the file name


def bundled_profiles() -> list[str]:
    return sorted(p.stem for p in PROFILE_DIR.glob("*.yaml"))


def _type_problems(data: dict[str, Any], index: LineIndex) -> list[Problem]:
    topics = data.get("topics")
    if not isinstance(topics, dict):
        return []
    problems = []
    for role, spec in topics.items():
        want = MESSAGE_TYPES.get(role)
        specs = spec if isinstance(spec, list) else [spec]
        for k, one in enumerate(specs):
            if want is None or not isinstance(one, dict) or not isinstance(one.get("type"), str):
                continue
            given = one["type"]
            if plain_type(given) != want:
                path: tuple[str | int, ...] = (
                    "topics",
                    role,
                    *((k,) if isinstance(spec, list) else ()),
                    "type",
                )
                problems.append(
                    index.problem(
                        path,
                        f"the bridge IO reads '{role}' as {want}, not '{given}'",
                        suggestion=want,
                    )
                )
    return problems


def _validation_problems(exc: ValidationError, index: LineIndex) -> list[Problem]:
    problems = []
    for err in exc.errors():
        loc = tuple(err["loc"])
        msg = err["msg"]
        suggestion = None
        if err["type"] == "extra_forbidden":
            msg = "unknown key"
            suggestion = closest_name(str(loc[-1]), _known_keys(loc[:-1]))
        elif err["type"] == "missing":
            msg = "required key is missing"
        problems.append(index.problem(loc, msg, where=format_path(loc), suggestion=suggestion))
    return problems


def _known_keys(parent: tuple[Any, ...]) -> list[str]:
    """The keys the model allows under ``parent`` (a key path), for "did you mean"."""
    model: Any = RobotProfile
    for part in parent:
        if isinstance(part, int):
            continue
        field = model.model_fields.get(part) if hasattr(model, "model_fields") else None
        if field is None:
            return []
        ann = field.annotation
        args = [a for a in getattr(ann, "__args__", ()) if hasattr(a, "model_fields")]
        model = ann if hasattr(ann, "model_fields") else (args[0] if args else None)
        if model is None:
            return []
    return [k for k in model.model_fields if k != "name"]


def load_profile_file(path: str | Path) -> RobotProfile:
    """A profile file as a ``RobotProfile``; ``InputError`` naming every problem otherwise."""
    p = Path(path)
    data, index = load_yaml(p)
    if not isinstance(data, dict):
        raise InputError([Problem(str(p), 1, "", "a robot profile must be a mapping of keys")])
    if "name" in data:
        raise InputError([index.problem(("name",), "unknown key (a profile is named by its file)")])
    problems = _type_problems(data, index)
    try:
        profile = RobotProfile.model_validate({**data, "name": p.stem})
    except ValidationError as exc:
        problems += _validation_problems(exc, index)
        raise InputError(problems) from None
    if problems:
        raise InputError(problems)
    return profile


def load_profile(name_or_path: str) -> RobotProfile:
    """A bundled profile by name (``hero``) or a profile file (``my_robot.yaml``)."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml", ".json") or path.exists():
        return load_profile_file(path)
    bundled = PROFILE_DIR / f"{name_or_path}.yaml"
    if bundled.is_file():
        return load_profile_file(bundled)
    names = bundled_profiles()
    raise InputError(
        [
            Problem(
                "--robot",
                None,
                "",
                f"no robot profile '{name_or_path}'; bundled: {', '.join(names)} "
                "(or give a profile file, NAME.yaml)",
                closest_name(name_or_path, names),
            )
        ]
    )
