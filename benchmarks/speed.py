"""Speed of recognition against the cost of kinematics (issue targets printed).

The standard case: Talos (38 velocity DoF) with both feet fixed, a 5-task stack (right hand,
left hand, head gaze, CoM over the feet, torso upright), sampled at 200 Hz with encoder noise
σ = 1e-4 rad, recognized with the default candidate library (22 candidates). For each motion
length it prints, measured in the same run (median of ``--repeat`` runs):

* the **kinematic floor**: the time needed to compute every candidate's value and Jacobian at
  every sample (:func:`kinematic_floor`: one pass of Pinocchio's kinematics per sample, each
  candidate's error and Jacobian from it);
* full recognition time (``taskrec.recognize``, contacts detected);
* their ratio, and how much faster than real time recognition runs;
* the peak memory recognition allocates (``tracemalloc``: NumPy's arrays included);
* and, for comparison, Pinocchio's frame kinematics alone (:func:`frame_floor`: placements
  and frame Jacobians of the candidates' frames and the CoM Jacobian, no candidate's value or
  Jacobian), with recognition's ratio to it.

Recognition decides on a 50 ms grid (``RecognitionSettings.decision_step``) after estimating
the velocities from every sample, so it computes the candidates' features at a tenth of the
samples the floor does.

Then the streaming recognizer (:class:`taskrec.sequence.stream.Recognizer`, one sample pushed at a
time):

* on the standard case, the time per pushed sample (amortized) and how long after the motion
  starts each of its moving tasks is first reported;
* on long motions (``--stream-lengths``, 10 s to 600 s: the standard stack with its hand
  targets moved every 5 s, so the motion never settles), the time per sample, how the cost
  grows with the length, and the peak resident memory of a process that simulates the motion
  and streams it (one process per length, so each peak is its own).

and how the standard case's cost grows with the number of candidates (half the library, then
all of it).

``python benchmarks/speed.py [--lengths 10 60 600] [--repeat 3] [--stream-lengths 10 60 600]``.
"""

from __future__ import annotations

import argparse
import multiprocessing
import resource
import statistics
import sys
import time
import tracemalloc
from collections.abc import Sequence

import numpy as np
import pinocchio as pin

import taskrec
from taskrec.control.simulate import EncoderNoise, add_encoder_noise
from taskrec.control.stackfile import scenario_from_dict
from taskrec.motion import Motion
from taskrec.recognition.candidates import default_candidates
from taskrec.recognition.features import collect
from taskrec.recognition.gaze_fit import default_point, gaze_series
from taskrec.robot import Robot
from taskrec.sequence.stream import Recognizer
from taskrec.sequence.stream_events import StreamEvent

#: Largest cost growth per unit of length (or of candidates) that counts as linear: the
#: issue's 600 s ≤ 70 × the 10 s case.
LINEAR = 70.0 / 60.0
DT = 0.005
SIGMA = 1e-4
STACK = {
    "robot": "talos",
    "dt": DT,
    "contacts": ["left_foot", "right_foot"],
    "tasks": [
        {"kind": "orientation", "frames": ["torso"], "gain": 5.0},
        {"kind": "position", "frames": ["right_hand"], "gain": 2.0, "offset": [0.2, -0.05, 0.1]},
        {"kind": "position", "frames": ["left_hand"], "gain": 1.5, "offset": [0.15, 0.05, 0.1]},
        {"kind": "gaze", "frames": ["head"], "gain": 1.0, "point": [2.0, -0.5, 1.2]},
        {"kind": "com", "dims": [0, 1], "gain": 3.0},
    ],
}


def moving_stack(duration: float) -> dict:
    """The standard stack over ``duration`` seconds with hand targets moved every 5 s: one hand
    (alternately out and back, so the hands stay where they can reach), the other 2.5 s
    later."""
    tasks = [dict(task) for task in STACK["tasks"]]
    names = ["torso", "right_hand", "left_hand", "gaze", "balance"]
    for task, name in zip(tasks, names, strict=True):
        task["name"] = name
    events = []
    k = 1
    while 5.0 * k < duration:
        sign = 1.0 if k % 2 else -1.0
        right = [0.08 * sign, 0.0, 0.04 * sign]  # forward and up, then back: no drift
        events.append({"at": 5.0 * k, "set": "right_hand", "offset": right})
        if 5.0 * k + 2.5 < duration:
            left = [0.06 * sign, 0.0, -0.03 * sign]
            events.append({"at": 5.0 * k + 2.5, "set": "left_hand", "offset": left})
        k += 1
    return {**STACK, "tasks": tasks, "events": events, "transition": 0.02, "duration": duration}


def standard_motion(robot: Robot, duration: float) -> Motion:
    """The standard case's motion of ``duration`` seconds, with encoder noise."""
    scenario = scenario_from_dict({**STACK, "duration": duration})
    clean = scenario.simulate(noisy=False)
    return add_encoder_noise(robot, clean, EncoderNoise(joints=SIGMA, free_flyer=0.0, seed=1))


#: Samples per chunk of the kinematic floor (its Jacobians are dropped after each chunk).
FLOOR_CHUNK = 4000


def kinematic_floor(robot: Robot, motion: Motion) -> float:
    """Seconds to compute every candidate's value and Jacobian at every sample: one pass of
    Pinocchio's kinematics per sample for all the candidates' frames and the CoM, then each
    candidate's error and Jacobian from it for all samples at once (``features.collect``, the
    code recognition uses on its decision grid; Pinocchio's ``log3``/``Jlog3``/``log6``/
    ``Jlog6`` per sample for orientations and poses), and the gaze's image-plane position of a
    point 1 m ahead. In chunks of :data:`FLOOR_CHUNK` samples, so that memory stays bounded."""
    entries = default_candidates(robot)
    gazes = [entry for entry in entries if entry.kind == "gaze"]
    frames = sorted({entry.frames[0] for entry in gazes})
    started = time.perf_counter()
    for first in range(0, len(motion), FLOOR_CHUNK):
        part = Motion(
            motion.t[first : first + FLOOR_CHUNK],
            motion.q[first : first + FLOOR_CHUNK],
            motion.robot,
            motion.joint_names,
        )
        _, paths = collect(robot, part, entries, frames)
        for entry in gazes:
            path = paths[entry.frames[0]]
            gaze_series(entry, path, default_point(path))
    return time.perf_counter() - started


def frame_floor(robot: Robot, motion: Motion) -> float:
    """Seconds Pinocchio takes for the frame placements and Jacobians alone (no candidate's
    value or Jacobian): a lower bound of any recognition."""
    model, data = robot.model, robot.model.createData()
    frames = sorted(
        {robot.frame_id(f) for entry in default_candidates(robot) for f in entry.frames}
        | {robot.frame_id(c) for c in ("left_foot", "right_foot")}
    )
    started = time.perf_counter()
    for q in motion.q:
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        for fid in frames:
            pin.getFrameJacobian(model, data, fid, pin.LOCAL)
        pin.jacobianCenterOfMass(model, data, q, False)
    return time.perf_counter() - started


def recognition(robot: Robot, motion: Motion) -> tuple[float, float]:
    """Seconds of one recognition, and the peak traced memory [bytes] of another (tracing
    slows Python down, so the two are separate runs)."""
    started = time.perf_counter()
    taskrec.recognize(robot, motion)
    seconds = time.perf_counter() - started
    tracemalloc.start()
    taskrec.recognize(robot, motion)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return seconds, float(peak)


def streamed(robot: Robot, motion: Motion) -> tuple[float, list[StreamEvent]]:
    """Seconds to push every sample of ``motion`` (and flush), and the events."""
    recognizer = Recognizer(robot)
    events = []
    started = time.perf_counter()
    for t, q in zip(motion.t, motion.q, strict=True):
        events += recognizer.push(t, q)
    events += recognizer.flush()
    return time.perf_counter() - started, events


def _stream_child(duration: float, out: multiprocessing.Queue) -> None:
    robot = taskrec.load_robot("talos")
    scenario = scenario_from_dict(moving_stack(duration))
    noise = EncoderNoise(joints=SIGMA, free_flyer=0.0, seed=1)
    motion = add_encoder_noise(robot, scenario.simulate(noisy=False), noise)
    seconds, events = streamed(robot, motion)
    out.put((len(motion), seconds, peak_rss(), len(events)))


def peak_rss() -> float:
    """This process's peak resident memory [bytes]: ``VmHWM`` (``ru_maxrss`` would carry the
    parent's peak over ``exec`` on Linux)."""
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("VmHWM:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024.0


def stream_long(duration: float) -> tuple[int, float, float, int]:
    """``(samples, seconds, peak RSS [bytes], events)`` of a fresh process that simulates the
    long motion of ``duration`` seconds and streams it."""
    context = multiprocessing.get_context("spawn")
    queue = context.Queue()
    child = context.Process(target=_stream_child, args=(duration, queue))
    child.start()
    result = queue.get()
    child.join()
    return result


def report_stream(robot: Robot, lengths: Sequence[float]) -> None:
    """The streaming recognizer's numbers and targets (module doc)."""
    motion = standard_motion(robot, 10.0)
    seconds, events = streamed(robot, motion)
    per_sample = seconds / len(motion) * 1e3
    truth = taskrec.recognize(robot, motion).moving
    first: dict[str, float] = {}
    for event in events:
        if event.kind == "started" and event.task.moving:
            first.setdefault(event.task.name, event.time - float(motion.t[0]))
    print("\nStreaming (taskrec.stream.Recognizer), standard case:")
    print(f"  {per_sample:.3f} ms per pushed sample ({len(motion)} samples, {seconds:.2f} s)")
    latency = [first.get(t.name, np.inf) for t in truth]
    for task, delay in zip(truth, latency, strict=True):
        print(f"  {task.name:<24} first reported {delay:.3f} s after the motion starts")
    rows = []
    if lengths:
        print(
            f"\n{'length [s]':>10} {'samples':>8} {'stream [s]':>11} {'ms/sample':>10} "
            f"{'× real time':>12} {'peak RSS':>10} {'events':>7}"
        )
    for length in lengths:
        samples, took, peak, count = stream_long(length)
        rows.append((length, took, peak))
        print(
            f"{length:>10g} {samples:>8d} {took:>11.2f} {took / samples * 1e3:>10.3f} "
            f"{length / took:>12.1f} {peak / 2**20:>7.0f} MiB {count:>7d}"
        )
    print("\nTargets (streaming):")
    print(f"  {'PASS' if per_sample <= 1.0 else 'FAIL'}  ≤ 1 ms per pushed sample")
    worst = max(latency) if latency else np.inf
    verdict = "PASS" if worst <= 0.3 else "FAIL"
    print(f"  {verdict}  every moving task reported ≤ 0.3 s after it starts (worst {worst:.3f} s)")
    if rows and min(r[0] for r in rows) == 10.0 and max(r[0] for r in rows) > 10.0:
        ten = next(r[1] for r in rows if r[0] == 10.0)
        longest, took, peak = max(rows)
        verdict = "PASS" if took <= LINEAR * longest / 10.0 * ten else "FAIL"
        print(f"  {verdict}  cost grows linearly ({longest:g} s costs {took / ten:.1f} × 10 s)")
        verdict = "PASS" if peak <= 2 * 2**30 else "FAIL"
        print(f"  {verdict}  {longest:g} s streamed within 2 GB (peak RSS {peak / 2**20:.0f} MiB)")


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lengths", type=float, nargs="+", default=[10.0], help="seconds")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument(
        "--stream-lengths", type=float, nargs="*", default=[10.0, 60.0, 600.0], help="seconds"
    )
    args = parser.parse_args(argv)
    robot = taskrec.load_robot("talos")
    print(
        f"Talos, both feet fixed, 5 tasks, {len(default_candidates(robot))} candidates, "
        f"{1 / DT:g} Hz, σ = {SIGMA:g} rad; median of {args.repeat} runs\n"
    )
    print(
        f"{'length [s]':>10} {'floor [s]':>10} {'recognition [s]':>16} {'ratio':>7} "
        f"{'× real time':>12} {'peak memory':>12} {'frames [s]':>11} {'ratio':>7}"
    )
    rows = {}
    for length in args.lengths:
        motion = standard_motion(robot, length)
        floors, frame_floors, times, peaks = [], [], [], []
        for _ in range(args.repeat):
            floors.append(kinematic_floor(robot, motion))
            frame_floors.append(frame_floor(robot, motion))
            seconds, peak = recognition(robot, motion)
            times.append(seconds)
            peaks.append(peak)
        floor, seconds = statistics.median(floors), statistics.median(times)
        frames = statistics.median(frame_floors)
        rows[length] = (floor, seconds, max(peaks), frames)
        print(
            f"{length:>10g} {floor:>10.3f} {seconds:>16.3f} {seconds / floor:>7.2f} "
            f"{length / seconds:>12.1f} {max(peaks) / 2**20:>9.0f} MiB {frames:>11.3f} "
            f"{seconds / frames:>7.1f}"
        )
    standard = rows.get(10.0)
    if standard is not None:
        floor, seconds, _, frames = standard
        print("\nTargets (standard case, 10 s):")
        print(f"  {'PASS' if seconds <= 3 * floor else 'FAIL'}  recognition ≤ 3 × kinematic floor")
        verdict = "PASS" if seconds <= 3 * frames else "FAIL"
        print(
            f"  {verdict}  recognition ≤ 3 × minimal Pinocchio floor "
            f"({seconds / frames:.1f} ×, frame kinematics alone)"
        )
        print(f"  {'PASS' if 10.0 / seconds >= 50 else 'FAIL'}  ≥ 50 × faster than real time")
        longest = max(rows)
        if longest > 10.0:
            growth = rows[longest][1] / seconds
            ok = growth <= LINEAR * longest / 10.0  # 600 s ≤ 70 × the 10 s case
            print(
                f"  {'PASS' if ok else 'FAIL'}  cost grows linearly ({longest:g} s costs "
                f"{growth:.1f} × the 10 s case, length ratio {longest / 10:g})"
            )
            peak = rows[longest][2]
            verdict = "PASS" if peak <= 2 * 2**30 else "FAIL"
            print(
                f"  {verdict}  {longest:g} s recognized within 2 GB (peak {peak / 2**20:.0f} MiB)"
            )
        report_candidates(robot, standard_motion(robot, 10.0), args.repeat)
    report_stream(robot, args.stream_lengths)
    return 0


def report_candidates(robot: Robot, motion: Motion, repeat: int) -> None:
    """Recognition time of the standard case with half the default candidates and all of them
    (the half keeps the stack's own tasks): the cost should grow linearly with their number."""
    library = default_candidates(robot)
    truth = {"position:right_hand", "position:left_hand", "gaze:head", "orientation:torso"}
    ordered = [c for c in library if c.name in truth or c.kind == "com"]
    ordered += [c for c in library if c not in ordered]
    print(f"\n{'candidates':>10} {'recognition [s]':>16} {'s per candidate':>16}")
    rows = []
    for count in (len(library) // 2, len(library)):
        subset = ordered[:count]
        times = []
        for _ in range(repeat):
            started = time.perf_counter()
            taskrec.recognize(robot, motion, candidates=subset)
            times.append(time.perf_counter() - started)
        seconds = statistics.median(times)
        rows.append((count, seconds))
        print(f"{count:>10d} {seconds:>16.3f} {seconds / count:>16.4f}")
    (few, t_few), (many, t_many) = rows
    ratio = (t_many / t_few) / (many / few)
    verdict = "PASS" if ratio <= LINEAR else "FAIL"
    print(f"  {verdict}  cost grows linearly with the candidates ({ratio:.2f} × proportional)")


if __name__ == "__main__":
    sys.exit(main())
