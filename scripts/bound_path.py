"""A plan as armc writes it (segments from `plan --format json`, samples from `--format csv`),
cut at its rest points into the pieces the bound parameterises."""

import csv
import io
import json
import subprocess

import numpy as np

MOTIONS = ("movj", "movl", "movc")
TCP_MOTIONS = ("movl", "movc")
# Samples closer than this along the TCP path are dropped (the CSV has 1e-6 mm; closer samples
# would turn its rounding into curvature).
MIN_STEP_MM = 0.02
# A piece shorter than this has no path to parameterise.
MIN_LENGTH_MM = 0.05


class Plan:
    def __init__(self, segments, duration, table, slowed_lines):
        self.segments = segments
        self.duration = duration
        self.t = table[:, 0]
        self.joints = table[:, 1:4]
        self.tcp = table[:, 4:7]
        self.slowed_lines = slowed_lines


def _run(cmd):
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({done.returncode}): {done.stderr.strip()[:500]}")
    return done.stdout


def load(armc, program, dt_ms):
    """Plans program with the armc binary: its segments, its samples every dt_ms, and the lines
    whose moves the planner slowed down (W303)."""
    data = json.loads(_run([armc, "plan", program, "--format", "json"]))
    text = _run([armc, "plan", program, "--format", "csv", "--dt", f"{dt_ms}ms"])
    rows = csv.reader(io.StringIO(text))
    header = next(rows)
    if header[:7] != ["t_s", "j1_deg", "j2_deg", "j3_deg", "x_mm", "y_mm", "z_mm"]:
        raise RuntimeError(f"unexpected plan CSV header {header}")
    table = np.array([[float(v) for v in r[:7]] for r in rows if r])
    diag = json.loads(_run([armc, "check", program, "--format", "json"]))
    slowed = set()
    for f in diag.get("files", []):
        for d in f.get("diagnostics", []):
            if d.get("code") == "W303":
                slowed.add(d.get("line"))
    return Plan(data["segments"], float(data["duration_s"]), table, slowed)


def pieces(plan):
    """The plan's rest-to-rest pieces: runs of motion segments that fly by every point but the
    last (a FINE end, a WAIT, a MAGNET or the program's end stops the arm)."""
    out = []
    run = []
    for seg in plan.segments:
        if seg["kind"] not in MOTIONS:
            if run:
                out.append(run)
            run = []
            continue
        run.append(seg)
        if seg.get("zone_mm") is None:
            out.append(run)
            run = []
    if run:
        out.append(run)
    return out


class Piece:
    """One rest-to-rest piece: TCP arc length s, TCP, actuated coordinates and TCP speed cap
    at the kept samples, and the time armc takes for it."""

    def __init__(self, s, tcp, act, vcap, armc_s, lines):
        self.s = s
        self.tcp = tcp
        self.act = act
        self.vcap = vcap
        self.armc_s = armc_s
        self.lines = lines

    @property
    def length(self):
        return float(self.s[-1])


def piece_path(plan, run, tcp_speed_limit):
    """The path of one run of TCP segments, or None if it is too short to parameterise."""
    t0 = run[0]["t_start_s"]
    t1 = run[-1]["t_end_s"]
    lo = max(int(np.searchsorted(plan.t, t0, side="right")) - 1, 0)
    hi = min(int(np.searchsorted(plan.t, t1, side="left")) + 1, len(plan.t))
    t = plan.t[lo:hi]
    tcp = plan.tcp[lo:hi]
    j = plan.joints[lo:hi]
    act = np.column_stack((j[:, 0], j[:, 1], j[:, 1] + j[:, 2]))
    # The TCP speed cap at each sample: the largest V of the segments moving then (two overlap
    # in a corner). A move the planner slowed (W303) is capped at the TCP limit instead: its
    # programmed V is at most that, so the bound stays a lower bound.
    starts = np.array([seg["t_start_s"] for seg in run])
    ends = np.array([seg["t_end_s"] for seg in run])
    vs = np.array(
        [
            tcp_speed_limit
            if seg.get("v_mm_s") is None or seg.get("line") in plan.slowed_lines
            else float(seg["v_mm_s"])
            for seg in run
        ]
    )
    active = (t[:, None] >= starts[None, :] - 1e-9) & (t[:, None] <= ends[None, :] + 1e-9)
    near = np.abs(t[:, None] - np.clip(t[:, None], starts, ends))
    nearest = np.argmin(near, axis=1)
    vcap = np.where(active.any(axis=1), np.max(np.where(active, vs, 0.0), axis=1), vs[nearest])
    step = np.linalg.norm(np.diff(tcp, axis=0), axis=1)
    s_all = np.concatenate(([0.0], np.cumsum(step)))
    if s_all[-1] < MIN_LENGTH_MM:
        return None
    keep = [0]
    for i in range(1, len(s_all)):
        if s_all[i] - s_all[keep[-1]] >= MIN_STEP_MM:
            keep.append(i)
    if s_all[-1] - s_all[keep[-1]] > 1e-9:
        if s_all[-1] - s_all[keep[-1]] < MIN_STEP_MM and len(keep) > 1:
            keep[-1] = len(s_all) - 1
        else:
            keep.append(len(s_all) - 1)
    keep = np.array(keep)
    # Each kept sample carries the largest cap of the samples it stands for.
    caps = np.maximum.reduceat(vcap, keep)
    caps = np.maximum(caps, np.concatenate((caps[1:], caps[-1:])))
    if len(keep) < 4:
        return None
    lines = sorted({seg["line"] for seg in run})
    return Piece(s_all[keep], tcp[keep], act[keep], caps, t1 - t0, lines)
