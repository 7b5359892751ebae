"""Records the motor codec's test vectors (tests/data/motor_codec_vectors.json)
from a line-by-line single-precision transcription of the MIT host and
motor-firmware arithmetic (SPIne's pack_cmd and unpack_reply, the
firmware's unpack_cmd and pack_reply: each operation rounded to a float, a
float-to-int conversion truncating), on which the core's codec is held.

The values: for each field of both robots' ranges, the range ends and one
float step either side of each, values on a quantisation threshold (the
code u's lower edge, u (high - low) / (2^bits - 1) + low, and the floats
either side of it) for codes spread over the range, and random values.

  .venv/bin/python analysis/record_codec_vectors.py [--out tests/data/motor_codec_vectors.json]
"""

import argparse
import json
from pathlib import Path

import numpy as np

from cheetah3.hardware.motor_protocol import CHEETAH3_RANGES, MINI_CHEETAH_RANGES, MotorRanges

REPOSITORY_ROOT = Path(__file__).resolve().parents[1]
F = np.float32
OUTPUT = REPOSITORY_ROOT / "tests" / "data" / "motor_codec_vectors.json"
FIELDS = ("position", "velocity", "kp", "kd", "torque")
RANGES = {"mini_cheetah": MINI_CHEETAH_RANGES, "cheetah3": CHEETAH3_RANGES}


def bits_of(field: str) -> int:
    return 16 if field == "position" else 12


def host_float_to_uint(x: float, low: float, high: float, bits: int) -> int:
    """pack_cmd: x = fminf(fmaxf(low, x), high); (int)((x - low) * top / span)."""
    value = min(max(F(x), F(low)), F(high))
    return int((value - F(low)) * F((1 << bits) - 1) / (F(high) - F(low)))


def uint_to_float(u: int, low: float, high: float, bits: int) -> float:
    """((float)u) * span / top + low."""
    return float(F(u) * (F(high) - F(low)) / F((1 << bits) - 1) + F(low))


def firmware_float_to_int(x: float, low: float, high: float, bits: int) -> int:
    """The firmware's float_to_uint on its reply: unclamped."""
    return int((F(x) - F(low)) * F((1 << bits) - 1) / (F(high) - F(low)))


def pack_command(values: dict, ranges: MotorRanges) -> str:
    p, v, kp, kd, t = (host_float_to_uint(values[f], *getattr(ranges, f), bits_of(f)) for f in FIELDS)
    frame = [p >> 8, p & 0xFF, v >> 4, ((v & 0xF) << 4) | (kp >> 8), kp & 0xFF, kd >> 4, ((kd & 0xF) << 4) | (t >> 8)]
    return bytes([*frame, t & 0xFF]).hex(" ")


def pack_reply(motor_id: int, values: dict, ranges: MotorRanges) -> str:
    p, v, t = (
        firmware_float_to_int(values[f], *getattr(ranges, f), bits_of(f)) for f in ("position", "velocity", "torque")
    )
    frame = [motor_id, p >> 8, p, v >> 4, ((v & 0xF) << 4) + (t >> 8), t]
    return bytes(value & 0xFF for value in frame).hex(" ")


def field_values(low: float, high: float, bits: int, rng: np.random.Generator) -> list[float]:
    """Range ends and their float neighbours, thresholds and their float
    neighbours, random values (all as doubles of floats or plain doubles)."""
    values = []
    for end in (low, high):
        f = F(end)
        values += [float(np.nextafter(f, F(-np.inf))), float(f), float(np.nextafter(f, F(np.inf)))]
    top = (1 << bits) - 1
    for u in np.unique(np.linspace(0, top, 41).astype(int)):
        edge = u * (high - low) / top + low  # the threshold in exact arithmetic
        f = F(edge)
        values += [edge, float(np.nextafter(f, F(-np.inf))), float(f), float(np.nextafter(f, F(np.inf)))]
    values += list(rng.uniform(low, high, 40))
    return values


def record() -> dict:
    rng = np.random.default_rng(25)
    vectors = {"fields": [], "commands": [], "replies": []}
    for name, ranges in RANGES.items():
        for field in FIELDS:
            low, high = getattr(ranges, field)
            for x in field_values(low, high, bits_of(field), rng):
                u = host_float_to_uint(x, low, high, bits_of(field))
                vectors["fields"].append(
                    {
                        "ranges": name,
                        "field": field,
                        "value": x,
                        "code": u,
                        "decoded": uint_to_float(u, low, high, bits_of(field)),
                    }
                )
        for _ in range(60):
            values = {f: float(rng.uniform(*getattr(ranges, f))) for f in FIELDS}
            vectors["commands"].append({"ranges": name, **values, "frame": pack_command(values, ranges)})
        # replies in range, and out of it as a board sends them (wrapped, spilled)
        for scale in [0.9] * 30 + [1.5] * 10:
            values = {f: float(rng.uniform(*(scale * np.array(getattr(ranges, f))))) for f in FIELDS}
            motor_id = int(rng.integers(0, 256))
            vectors["replies"].append(
                {"ranges": name, "motor_id": motor_id, **values, "frame": pack_reply(motor_id, values, ranges)}
            )
    return vectors


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=OUTPUT, help=f"the vectors' file (default {OUTPUT})")
    args = parser.parse_args(argv)
    args.out.write_text(json.dumps(record(), indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
