"""Does compressing scans pay off over rosbridge? JSON (the default) vs CBOR vs PNG.

rosbridge_server offers a subscriber ``compression: cbor`` (the whole ``publish`` message as
CBOR in a binary frame, ``float32[]`` arrays as RFC 8746 typed arrays) and ``compression:
png`` (the JSON text packed into an RGBA PNG, base64 in a ``{"op": "png"}`` text frame).
This measures, for one scan, the bytes on the wire, the encoding time (the robot's side),
the decoding time to a numpy array of ranges (the laptop's side), the time on a link, and
the resulting cost per scan and per second at the laser's rate, side by side with JSON.

Two scans:

* the simulator's (``pico-bt sim serve``): 1000 beams, whole millimetres, so JSON writes
  short numbers ("1.234");
* a real PICO Hokuyo's (``issues show 11``): 1081 beams at 36 Hz, ``float32`` ranges, which
  rosbridge writes in JSON as the double nearest each float32 (~18 digits per beam).

The encoders follow rosbridge_library's ``cbor_conversion`` and ``pngcompression``; the
decoders are what a client would run (``cbor2``, Pillow). Run: ``python bench/bench_compression.py``.
"""

from __future__ import annotations

import base64
import io
import json
import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import cbor2
import numpy as np
from PIL import Image

from pico_bt.core import rosmsg
from pico_bt.core.io import LaserData
from pico_bt.sim import SimIO
from pico_bt.worlds.maps import load_map

MAP = Path(__file__).resolve().parent.parent / "maps" / "escape_room.yaml"
LINKS_MBIT_S = {"loopback": None, "WiFi 20 Mbit/s": 20.0, "WiFi 5 Mbit/s": 5.0}
REPEATS = 300
FLOAT32_LE_TAG = 85  # RFC 8746: typed array of float32, little endian


def sim_scan() -> tuple[LaserData, float]:
    sio = SimIO(load_map(MAP), "realistic", 0)
    sio.sleep(0.1)
    scan = sio.read_laser_data()
    assert scan is not None
    return scan, 10.0


def hokuyo_scan(sim: LaserData) -> tuple[LaserData, float]:
    """1081 float32 beams over +-2.356 rad (the sim's scene resampled, with 1 cm noise)."""
    rng = np.random.default_rng(0)
    angles = np.linspace(-2.356, 2.356, 1081)
    ranges = np.interp(angles, sim.angles, sim.ranges) + rng.normal(0.0, 0.01, angles.size)
    r32 = np.clip(ranges, 0.023, 60.0).astype(np.float32).astype(np.float64)
    scan = LaserData(0.023, 60.0, -2.356, 2.356, 0.004363, r32, 0.0)
    return scan, 36.0


def frame_of(scan: LaserData) -> dict[str, Any]:
    return {"op": "publish", "topic": "/scan", "msg": rosmsg.laser_scan(scan, "laser")}


# --- the three encodings (robot side) and their decoders (laptop side) ---------------------


def json_encode(scan: LaserData) -> str:
    return json.dumps(frame_of(scan))


def json_decode(data: str | bytes) -> np.ndarray:
    return np.asarray(json.loads(data)["msg"]["ranges"], dtype=np.float64)


def cbor_encode(scan: LaserData) -> bytes:
    frame = frame_of(scan)
    ranges = np.asarray(scan.ranges, dtype="<f4").tobytes()
    frame["msg"]["ranges"] = cbor2.CBORTag(FLOAT32_LE_TAG, ranges)
    return bytes(cbor2.dumps(frame))


def cbor_decode(data: str | bytes) -> np.ndarray:
    doc = cbor2.loads(data)
    tag = doc["msg"]["ranges"]
    raw = tag.value if isinstance(tag, cbor2.CBORTag) else tag
    return np.frombuffer(raw, dtype="<f4").astype(np.float64)


def png_encode(scan: LaserData) -> str:
    text = json_encode(scan).encode()
    width = max(1, math.floor(math.sqrt(len(text) / 4.0)))
    height = math.ceil(len(text) / 4.0 / width)
    padded = text.ljust(width * height * 4, b"\n")
    buf = io.BytesIO()
    Image.frombytes("RGBA", (width, height), padded).save(buf, "png")
    return json.dumps({"op": "png", "data": base64.b64encode(buf.getvalue()).decode()})


def png_decode(data: str | bytes) -> np.ndarray:
    png = base64.b64decode(json.loads(data)["data"])
    with Image.open(io.BytesIO(png)) as im:
        text = im.tobytes().rstrip(b"\n")
    return json_decode(text)


CODECS: dict[str, tuple[Callable[[LaserData], str | bytes], Callable[[Any], np.ndarray]]] = {
    "json": (json_encode, json_decode),
    "cbor": (cbor_encode, cbor_decode),
    "png": (png_encode, png_decode),
}


def timed(fn: Callable[[], Any]) -> float:
    fn()
    t0 = time.perf_counter()
    for _ in range(REPEATS):
        fn()
    return (time.perf_counter() - t0) / REPEATS


def main() -> None:
    sim, sim_hz = sim_scan()
    for name, (scan, hz) in {
        "simulator 1000 beams (mm)": (sim, sim_hz),
        "Hokuyo 1081 beams (float32)": hokuyo_scan(sim),
    }.items():
        print(f"\n{name}, {hz:g} Hz")
        rows = {}
        for codec, (enc, dec) in CODECS.items():
            data = enc(scan)
            size = len(data if isinstance(data, bytes) else data.encode())
            back = dec(data)
            assert np.allclose(back, scan.ranges, atol=1e-6), codec
            rows[codec] = (
                size,
                timed(lambda e=enc, s=scan: e(s)),
                timed(lambda d=dec, x=data: d(x)),
            )
        base = rows["json"]
        header = f"  {'':6} {'bytes':>7} {'x json':>7} {'encode ms':>10} {'decode ms':>10}"
        for link in LINKS_MBIT_S:
            header += f" {link[:17]:>18}"
        print(header + "   (per scan: encode + wire + decode, ms; x json)")
        for codec, (size, enc_s, dec_s) in rows.items():
            line = f"  {codec:6} {size:7d} {size / base[0]:7.2f} {enc_s * 1e3:10.3f} {dec_s * 1e3:10.3f}"
            for mbit in LINKS_MBIT_S.values():
                wire = 0.0 if mbit is None else size * 8 / (mbit * 1e6)
                total = enc_s + wire + dec_s
                wire0 = 0.0 if mbit is None else base[0] * 8 / (mbit * 1e6)
                line += f" {total * 1e3:9.2f} ({total / (base[1] + wire0 + base[2]):4.2f}x)"
            print(line)
        for codec, (size, _, dec_s) in rows.items():
            print(
                f"  {codec:6} at {hz:g} Hz: {size * hz / 1e3:7.1f} kB/s on the link, "
                f"{dec_s * hz * 1e3:5.1f} ms/s of the laptop's CPU decoding"
            )


if __name__ == "__main__":
    main()
