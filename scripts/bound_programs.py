"""The programs the bound is measured on: the examples, and programs generated here (the issue's
squares, straight lines, short moves, polylines and circles)."""

import math
from pathlib import Path

# The square: 100 mm a side in a horizontal plane, flown by at three corners, back to
# its first corner at rest.
SQUARE_CORNER = (200.0, -50.0, 120.0)
SQUARE_SIDE = 100.0


def _move(target, v, zone):
    end = f" ZONE={zone:g}mm" if zone is not None else ""
    return f"  MOVL {target} V={v:g}mm/s{end}"


def _pose(p):
    return f"POSE({p[0]:g}mm, {p[1]:g}mm, {p[2]:g}mm)"


def square(v, zone):
    x, y, z = SQUARE_CORNER
    d = SQUARE_SIDE
    corners = [(x + d, y, z), (x + d, y + d, z), (x, y + d, z)]
    body = [f"  MOVJ {_pose(SQUARE_CORNER)}"]
    body += [_move(_pose(c), v, zone) for c in corners]
    body.append(_move(_pose(SQUARE_CORNER), v, None))
    return body


def line(a, b, v):
    return [f"  MOVJ {_pose(a)}", _move(_pose(b), v, None)]


def zigzag(n, step, width, v, zone):
    """n moves of a zigzag in x, step mm forward and width mm across each."""
    x, y, z = 200.0, -(n * step) / 2.0, 110.0
    body = [f"  MOVJ {_pose((x, y, z))}"]
    for i in range(1, n + 1):
        p = (x + (width if i % 2 else 0.0), y + i * step, z)
        body.append(_move(_pose(p), v, zone if i < n else None))
    return body


def circle(r, v):
    """A full circle of radius r in two MOVCs, flown by halfway."""
    cx, cy, z = 240.0, 0.0, 120.0
    start = (cx + r, cy, z)
    return [
        f"  MOVJ {_pose(start)}",
        f"  MOVC {_pose((cx, cy + r, z))}, {_pose((cx - r, cy, z))} V={v:g}mm/s ZONE=2mm",
        f"  MOVC {_pose((cx, cy - r, z))}, {_pose(start)} V={v:g}mm/s",
    ]


def _program(name, body):
    return "\n".join([f"PROGRAM {name}", "PROC main()", *body, "END", ""])


def generated():
    """(name, text, expected) for every generated program; expected, for a straight line or a
    circle, says what it is (kind, length or radius, V) so its analytic time can be checked."""
    out = []
    for v in (50, 150, 250):
        for zone in (5, 20, None):
            label = f"ZONE={zone}mm" if zone is not None else "FINE"
            out.append((f"square V={v} {label}", _program("square", square(v, zone)), None))
    for length, v in ((100, 100), (100, 250), (100, 50), (20, 100), (10, 250), (2, 100)):
        a = (190.0, 0.0, 120.0)
        b = (190.0 + length, 0.0, 120.0)
        out.append((f"line {length}mm V={v}", _program("line", line(a, b, v)), ("line", length, v)))
    a, b = (210.0, -60.0, 140.0), (210.0, 60.0, 140.0)
    out.append(("line 120mm across V=200", _program("line", line(a, b, 200)), ("line", 120.0, 200)))
    out.append(("zigzag 20x10mm V=200 ZONE=3mm", _program("zigzag", zigzag(20, 10.0, 10.0, 200, 3)), None))
    out.append(("zigzag 40x2mm V=100 ZONE=0.5mm", _program("zigzag", zigzag(40, 2.0, 2.0, 100, 0.5)), None))
    out.append(("circle r=30mm V=100", _program("circle", circle(30.0, 100)), ("circle", 30.0, 100)))
    out.append(("circle r=30mm V=250", _program("circle", circle(30.0, 250)), ("circle", 30.0, 250)))
    return out


def trapezoid(length, v, accel):
    """The least time of a straight move from rest to rest under a speed cap and an acceleration
    limit alone: L/V + V/A, or 2 sqrt(L/A) when it never reaches V."""
    if length >= v * v / accel:
        return length / v + v / accel
    return 2.0 * (length / accel) ** 0.5


def circle_time(r, v, accel, steps=20_000):
    """The least time once round a circle from rest to rest under a speed cap and a TCP
    acceleration limit alone, tangential and centripetal together: |a| <= A."""
    top = min(v, (accel * r) ** 0.5)
    ds = 2.0 * math.pi * r / steps

    def sweep():
        out = [0.0]
        for _ in range(steps):
            u = out[-1]
            along = max(accel * accel - (u * u / r) ** 2, 0.0) ** 0.5
            out.append(min((u * u + 2.0 * along * ds) ** 0.5, top))
        return out

    up = sweep()
    down = sweep()[::-1]
    speed = [min(a, b) for a, b in zip(up, down)]
    return sum(2.0 * ds / (speed[i] + speed[i + 1]) for i in range(steps))


def write(directory):
    """Writes the generated programs into directory; returns (name, path, expected) triples."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    out = []
    for i, (name, text, expected) in enumerate(generated()):
        path = directory / f"p{i:02d}.arm"
        path.write_text(text)
        out.append((name, path, expected))
    return out
