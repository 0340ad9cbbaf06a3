"""Recognition accuracy on random Talos scenarios.

Run: ``python benchmarks/recognition.py`` (``--scenarios N``, ``--seed S``, ``--quick`` for a
10-scenario smoke run, ``--failures`` to print every misrecognized or inaccurate scenario with
hints of the recurring patterns, ``--jobs J`` worker processes, ``--undamped`` to draw only
scenarios where the controller damps no moving task). The full run (50 scenarios) takes about
4 minutes on 2 shared cores.

Protocol. ``--split dev`` (the default) is what one looks at and tunes on: seed series 0 (or
``--seed S`` below ``TEST_SEED``), 50 scenarios; with the defaults it is the run this benchmark
always made. ``--split test`` is the disjoint series ``TEST_SEED`` (1 000 000; ``--seed`` is
refused), 100 scenarios per σ by default, to be reported and never tuned on. ``--generator``
names what made the motions: ``taskrec`` (our SoT), ``pink``, ``placo``, ``tsid`` (the same
draws run by those controllers, each in its own environment, made on first use:
:mod:`taskrec.experiments.third_party`; scored against the truth in that controller's own
conventions, a task that only regularizes it scored neither way; a generator failure is
counted among the rejections), or ``all`` (each in turn). For taskrec,
``--damping D``, ``--damping-threshold T``, ``--control-period S`` and ``--log-period S``
re-simulate each drawn scenario under that controller
(:mod:`taskrec.experiments.controller_variants`: the draw and its rejections stay the default
controller's, the variant's motion is scored as it comes, limits reached or not); recognition
is told none of it and keeps its defaults. True gains are compared at the motion's sampling
period (:func:`taskrec.experiments.controller_variants.logged_gain`). The output starts with
the frozen settings: split, seeds, generator and the ``RecognitionSettings`` recognition used.

Each scenario
(:func:`taskrec.experiments.scenarios.random_scenario`: a random stack of 2–6 tasks below both
feet, dt = 5 ms, 4 s) is observed with encoder noise σ ∈ {0, 1e-4, 1e-3} rad
(:func:`taskrec.add_encoder_noise`), recognized with the default candidates and detected
contacts (:func:`taskrec.recognize`), and replayed (:func:`taskrec.replay`). Printed per σ:

* **precision** and **recall of the moving tasks**, over all scenarios: a recognized moving task
  matches a true moving task when kind, frames (or joints) and dims are equal. No equivalence is
  counted for moving tasks (the scenarios exclude the combinations where one would be needed, see
  :mod:`taskrec.experiments.scenarios`; a moving pose is not a moving position plus orientation:
  under one gain its frame follows a screw, not a straight line);
* **holds found**: the share of true holds recognized as holds of the same candidate; a pose hold
  also counts as found when the position and orientation holds of its frame are both recognized
  (the same rows, all held constant);
* **median gain error** ``|ĝ - g| / g`` over matched moving tasks;
* **median target error** over matched moving tasks, in two columns: position-like [m]
  (position, com, relative position: Euclidean; a pose's translation) and angular [rad]
  (orientation: angle of ``R̂ᵀ R``; a pose's rotation; gaze: the angle between the true and the
  recovered point as seen from the head's final position; posture: Euclidean norm over joints);
* **median replay joint RMS** (:attr:`taskrec.ReplayReport.joint_rms`, against the noisy
  observation, so it includes σ);
* **time per scenario**: recognition plus replay, median and largest.

A second table per σ gives precision and recall with 95 % Wilson score intervals (over tasks,
which within one scenario are not independent draws: indicative), and the tails of the errors
of the matched moving tasks: median, 90th percentile and worst of the gain error [%] and of the
target errors [mm] and [rad].

The same table follows for the scenarios where the controller damps no moving task: its damped
pseudo-inverse (:class:`taskrec.control.controller.SolverSettings`) acts wherever a singular value
of ``J_i P_{i-1}`` is below 0.1, and there the motion does not follow ``ė = -λ e``, the model
recognition inverts (:attr:`taskrec.experiments.scenarios.RandomScenario.conditioning`).

Then the targets with PASS/FAIL, on all scenarios and on the undamped ones: for σ ≤ 1e-4,
precision and recall ≥ 0.98, median gain error ≤ 2 %, median target error ≤ 5 mm and
≤ 0.02 rad, median replay RMS ≤ 1e-2 rad; for σ = 1e-3, precision and recall ≥ 0.9.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import time
from collections import Counter
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace
from functools import cache
from typing import Any

import numpy as np
import pinocchio as pin
from calibration import calibration_lines

import taskrec
from taskrec.control.controller import SolverSettings
from taskrec.experiments.controller_variants import (
    ControllerVariant,
    logged_gain,
    simulate_variant,
)
from taskrec.experiments.scenario_checks import task_conditioning
from taskrec.experiments.scenarios import DT, RandomScenario, random_scenario, scenario_rng
from taskrec.motion import Motion
from taskrec.recognition.result import RecognitionResult, RecognizedTask
from taskrec.robot import Robot

#: Encoder noise levels [rad].
SIGMAS = (0.0, 1e-4, 1e-3)
#: Scenarios of a full run and of a ``--quick`` one.
FULL_SCENARIOS = 50
QUICK_SCENARIOS = 10
#: A matched task is inaccurate beyond these (for ``--failures``): gain share, m, rad.
GAIN_TOLERANCE = 0.02
POSITION_TOLERANCE = 5e-3
ANGLE_TOLERANCE = 0.02
_POSITION_LIKE = ("position", "com", "relative_position", "relative_position_in_a")
#: Below this singular value of ``J_i P_{i-1}`` the controller damps a task [task units/rad].
DAMPING_THRESHOLD = SolverSettings().damping_threshold
#: A recognized extra task explaining less than this share of the motion is a "small extra".
SMALL_SHARE = 0.005
#: Seed series of the splits: dev (what one looks at and tunes on; ``--seed`` picks another dev
#: series, below TEST_SEED) and test (disjoint, only reported, never tuned on).
DEV_SEED = 0
TEST_SEED = 1_000_000
#: Scenarios per σ of a test run.
TEST_SCENARIOS = 100
#: Generators the protocol names, and those this file can run today.
GENERATORS = ("taskrec", "pink", "placo", "tsid", "all")
AVAILABLE_GENERATORS = GENERATORS
#: How each third-party generator runs (its defaults in taskrec.experiments.third_party).
THIRD_PARTY_RATES = {
    "pink": "pink weighted QP (daqp), feet as equality constraints, default limits, 5 ms",
    "placo": "placo kinematics solver, first task hard, others soft, limits on, 5 ms",
    "tsid": "TSID inverse dynamics (PD, critically damped), 1 ms logged every 5th (200 Hz)",
}
#: The scenarios' own controller (default settings, 5 ms, logged at every step).
DEFAULT_VARIANT = ControllerVariant()
#: z of a two-sided 95 % interval.
Z95 = 1.959963984540054


# --- matching ----------------------------------------------------------------------------------


def task_key(
    kind: str, frames: Sequence[str], joints: Sequence[str], dims: Sequence[int] | None
) -> str:
    """What a task acts on, as a string: kind, frames or joints, and dims for position-like
    kinds (all three axes when None), e.g. ``com[01]`` or ``posture:head_1_joint,head_2_joint``."""
    what = ",".join(joints) if kind == "posture" else ",".join(frames)
    key = f"{kind}:{what}" if what else kind
    if kind in (*_POSITION_LIKE, "frame"):
        key += "[" + "".join(str(d) for d in (dims if dims is not None else (0, 1, 2))) + "]"
    return key


def pose_parts(frames: Sequence[str]) -> list[str]:
    """The keys of a frame's world position on all axes and of its orientation: the two tasks
    a pose is made of, in the conventions that split it (placo's frame task, TSID's decoupled
    pose)."""
    return [task_key("position", frames, [], None), task_key("orientation", frames, [], None)]


def entry_key(entry: dict[str, Any]) -> str:
    """The key of a stack-file entry."""
    return task_key(
        entry["kind"], entry.get("frames", []), entry.get("joints", []), entry.get("dims")
    )


def recognized_key(task: RecognizedTask) -> str:
    """The key of a recognized task."""
    return task_key(task.kind, task.frames, task.joints, task.dims or None)


def hold_found(key: str, entry: dict[str, Any], recognized_holds: set[str]) -> bool:
    """True when the true hold ``entry`` (of key ``key``) is among the recognized holds, a pose
    hold also as the position and orientation holds of its frame."""
    if key in recognized_holds:
        return True
    if entry["kind"] != "pose":
        return False
    return set(pose_parts(entry["frames"])) <= recognized_holds


#: Kinds whose hold keeps a frame's whole placement (or, for position and orientation, part of
#: it), in any controller's convention: held constant, the same rows are constrained.
_PLACEMENT_KINDS = ("pose", "pose_decoupled")


def placement_held(entry: dict[str, Any], recognized_holds: set[str]) -> bool:
    """True when a true hold on a frame's placement is among the recognized holds in another
    convention: a pose (log6) and TSID's decoupled pose are the same constraint as the
    position and orientation holds of that frame, and a position
    or orientation hold is part of a recognized pose hold."""
    frames = entry.get("frames") or []
    if len(frames) != 1 or entry["kind"] not in (*_PLACEMENT_KINDS, "position", "orientation"):
        return False
    pose = task_key("pose", frames, [], None)
    parts = set(pose_parts(frames))
    if entry["kind"] in ("position", "orientation"):
        return pose in recognized_holds
    return pose in recognized_holds or parts <= recognized_holds


def hold_true(task: RecognizedTask, true_holds: Sequence[dict[str, Any]]) -> bool:
    """True when a recognized hold is a true hold, or part of one or in another convention
    of one (a frame's placement held: :func:`placement_held`)."""
    key = recognized_key(task)
    for entry in true_holds:
        if entry.get("key", entry_key(entry)) == key:
            return True
        placement = (*_PLACEMENT_KINDS, "position", "orientation")
        same_frame = list(entry.get("frames") or []) == list(task.frames)
        if same_frame and len(task.frames) == 1 and {entry["kind"], task.kind} <= set(placement):
            return True
    return False


def task_records(
    result: RecognitionResult,
    found_moving: dict[str, RecognizedTask],
    true_moving: Sequence[str],
    true_holds: Sequence[dict[str, Any]],
) -> list[dict[str, Any]]:
    """Per recognized task (moving ones by key, in the truth's conventions), its evidence
    numbers, its confidence and whether it is true: a moving task when its key is a true moving
    task's, a hold when :func:`hold_true`."""
    records = []
    for key, task in found_moving.items():
        records.append(_record(key, task, key in true_moving))
    for task in result.tasks:
        if not task.moving:
            records.append(_record(recognized_key(task), task, hold_true(task, true_holds)))
    for task in result.unsupported:  # reported too, left out of the stack
        key = recognized_key(task)
        true = key in true_moving if task.moving else hold_true(task, true_holds)
        records.append(_record(key, task, true))
    return records


def _record(key: str, task: RecognizedTask, true: bool) -> dict[str, Any]:
    return {
        "key": key,
        "evidence": task.evidence,
        "score": task.score if task.moving else None,
        "noise_score": task.noise_score,
        "support": task.support,
        "confidence": task.confidence,
        "true": true,
    }


# --- target errors -----------------------------------------------------------------------------


def target_errors(
    kind: str, truth: dict[str, Any], found: RecognizedTask, head_final: np.ndarray
) -> tuple[float | None, float | None]:
    """``(position error [m], angular error [rad])`` of a matched task's recovered target
    (None where the kind has no such part); ``truth`` is the true task's spec and
    ``head_final`` the head's final position [m], shape ``(3,)``."""
    if kind in _POSITION_LIKE:
        return _distance(truth["target"], found.target), None
    if kind == "posture":
        return None, _distance(truth["target"], found.target)
    if kind == "orientation":
        return None, _rotation_angle(truth["target"], found.target)
    if kind in ("pose", "pose_decoupled"):
        true_pose, found_pose = truth["target"], found.target
        return (
            _distance(true_pose["translation"], found_pose["translation"]),
            _rotation_angle(true_pose["rotation"], found_pose["rotation"]),
        )
    if kind == "gaze":
        return None, _seen_angle(np.asarray(truth["point"]), np.asarray(found.point), head_final)
    raise ValueError(f"no target error for kind '{kind}'")


def _distance(a: Any, b: Any) -> float:
    return float(np.linalg.norm(np.asarray(a, dtype=float) - np.asarray(b, dtype=float)))


def _rotation_angle(a: Any, b: Any) -> float:
    return float(
        np.linalg.norm(pin.log3(np.asarray(b, dtype=float).T @ np.asarray(a, dtype=float)))
    )


def _seen_angle(a: np.ndarray, b: np.ndarray, eye: np.ndarray) -> float:
    """Angle [rad] between points ``a`` and ``b`` [m] as seen from ``eye`` [m]."""
    u, v = a - eye, b - eye
    cosine = float(u @ v / (np.linalg.norm(u) * np.linalg.norm(v)))
    return float(np.arccos(np.clip(cosine, -1.0, 1.0)))


# --- one scenario ------------------------------------------------------------------------------


@dataclass
class MatchedTask:
    """A true moving task that recognition found, and how well.

    Attributes:
        key: What it acts on (:func:`task_key`).
        gain_error: ``|ĝ - g| / g``, or None when no gain was recovered.
        position_error: Target error [m] (position-like part), or None.
        angle_error: Target error [rad] (angular part), or None.
    """

    key: str
    gain_error: float | None
    position_error: float | None
    angle_error: float | None

    @property
    def inaccurate(self) -> bool:
        return (
            (self.gain_error is None or self.gain_error > GAIN_TOLERANCE)
            or (self.position_error or 0.0) > POSITION_TOLERANCE
            or (self.angle_error or 0.0) > ANGLE_TOLERANCE
        )


@dataclass
class Trial:
    """One scenario observed at one noise level, recognized and replayed.

    Attributes:
        index: Scenario index in the seeded series.
        sigma: Encoder noise [rad].
        true_moving: Keys of the true moving tasks.
        true_holds: Keys of the true holds.
        found_moving: Keys of the recognized moving tasks.
        holds_found: Keys of the true holds recognized as holds.
        found_holds: Keys of all the recognized holds.
        matched: The true moving tasks recognized, with their errors.
        replay_rms: Replay joint RMS [rad].
        seconds: Recognition plus replay [s].
        complete: Recognition's own verdict (no motion left unexplained).
        damped: True moving tasks the controller damps somewhere (smallest singular value of
            ``J_i P_{i-1}`` below the solver's damping threshold), with that value.
        found_explained: Per recognized moving task, the share of the motion it explained.
        found_evidence: Per recognized moving task, its evidence (``model``, ``law``, ``none``).
        verdict: Recognition's verdict (``explained``, ``partial``, ``unexplained``).
        records: Per recognized task, its evidence numbers and confidence and whether it is
            true (:func:`task_records`), for the calibration of confidences.
        true_stack: The true stack, one printable line per task, priority order.
        found_stack: The recognized stack, likewise, plus the stop criterion.
        via_alternative: True moving tasks found as an alternative of a recognized entry
            (:func:`alternatives_as_truth`).
        hedged: Recognized moving entries that list alternatives.
    """

    index: int
    sigma: float
    true_moving: list[str]
    true_holds: list[str]
    found_moving: list[str]
    holds_found: list[str]
    found_holds: list[str]
    matched: list[MatchedTask]
    replay_rms: float
    seconds: float
    complete: bool
    damped: dict[str, float] = field(default_factory=dict)
    found_explained: dict[str, float] = field(default_factory=dict)
    found_evidence: dict[str, str] = field(default_factory=dict)
    verdict: str = ""
    records: list[dict[str, Any]] = field(default_factory=list)
    true_stack: list[str] = field(default_factory=list)
    found_stack: list[str] = field(default_factory=list)
    via_alternative: list[str] = field(default_factory=list)
    hedged: int = 0

    @property
    def misrecognized(self) -> bool:
        """The moving sets differ, or a hold was missed."""
        return set(self.true_moving) != set(self.found_moving) or len(self.holds_found) < len(
            self.true_holds
        )

    @property
    def inaccurate(self) -> bool:
        return any(m.inaccurate for m in self.matched)


@dataclass
class ScenarioRun:
    """The trials of one scenario and what generating it took."""

    index: int
    trials: list[Trial]
    attempts: int
    rejections: dict[str, int]
    seconds: float
    settings: str = ""


@cache
def talos() -> Robot:
    return taskrec.load_robot("talos")


def noise_seed(seed: int, index: int, level: int) -> int:
    """Seed of the encoder noise of scenario ``index`` at noise level number ``level``."""
    return int(np.random.SeedSequence([seed, index, level]).generate_state(1)[0])


def run_scenario(
    seed: int,
    index: int,
    undamped: bool = False,
    sigmas: Sequence[float] = SIGMAS,
    variant: ControllerVariant = DEFAULT_VARIANT,
    keep_limits: bool = False,
) -> ScenarioRun:
    """Draw scenario ``index`` of the series ``seed`` (only among those where the controller
    damps no moving task when ``undamped``; draws reaching a joint limit kept when
    ``keep_limits``), re-simulate it under ``variant`` unless that is
    the default controller (:func:`taskrec.experiments.controller_variants.simulate_variant`:
    the draw and its rejections are the default controller's, the variant's motion is scored
    as it is), then observe, recognize and replay it at every noise level."""
    robot = talos()
    started = time.perf_counter()
    scenario = random_scenario(
        robot, scenario_rng(seed, index), reject_damped=undamped, keep_limits=keep_limits
    )
    clean, conditioning = _variant_motion(robot, scenario, variant)
    generated = time.perf_counter() - started
    trials = []
    settings = ""
    for level, sigma in enumerate(sigmas):
        motion = clean
        if sigma > 0:
            noise = taskrec.EncoderNoise(joints=sigma, seed=noise_seed(seed, index, level))
            motion = taskrec.add_encoder_noise(robot, motion, noise)
        started = time.perf_counter()
        result = taskrec.recognize(robot, motion)
        rms = _replay_rms(robot, result, motion)
        seconds = time.perf_counter() - started
        settings = repr(result.settings)
        trial = evaluate(
            robot, scenario, result, rms, index, sigma, seconds, variant, clean, conditioning
        )
        trials.append(trial)
    return ScenarioRun(index, trials, scenario.attempts, scenario.rejections, generated, settings)


def _variant_motion(
    robot: Robot, scenario: RandomScenario, variant: ControllerVariant
) -> tuple[Motion, dict[str, float]]:
    """The noise-free motion scored and its tasks' conditioning (the scenario's own for the
    default controller; else recomputed on the variant's motion)."""
    if variant.is_default:
        return scenario.motion, scenario.conditioning
    motion = simulate_variant(robot, scenario, variant)
    control, _, _ = variant.periods(scenario.dt)
    return motion, task_conditioning(robot, scenario.build_stack(robot, dt=control), motion)


def evaluate(
    robot: Robot,
    scenario: RandomScenario,
    result: RecognitionResult,
    replay_rms: float,
    index: int,
    sigma: float,
    seconds: float,
    variant: ControllerVariant = DEFAULT_VARIANT,
    motion: Motion | None = None,
    conditioning: dict[str, float] | None = None,
) -> Trial:
    """Compare a recognized stack with the scenario's true one.

    ``motion`` is the noise-free motion recognized (the scenario's own when None) and
    ``conditioning`` its tasks' smallest singular values (the scenario's when None). A true
    gain ``λ`` [1/s], applied at the variant's control period, is compared with the recognized
    discrete gain at the log period through
    :func:`taskrec.experiments.controller_variants.logged_gain` (``λ`` itself when the motion is
    logged at its control period, as in the default scenarios)."""
    found_moving = {recognized_key(t): t for t in result.tasks if t.moving}
    found_holds = {recognized_key(t) for t in result.tasks if not t.moving}
    true_keys = {
        entry_key(e) for e, hold in zip(scenario.entries, scenario.holds, strict=True) if not hold
    }
    found_moving, via = alternatives_as_truth(robot, found_moving, true_keys)
    head_final = _head_final(robot, scenario.motion if motion is None else motion)
    control, log, _ = variant.periods(scenario.dt)
    true_moving, true_holds, holds_found, matched = [], [], [], []
    true_hold_entries: list[dict[str, Any]] = []
    for entry, truth, hold in zip(scenario.entries, scenario.targets, scenario.holds, strict=True):
        key = entry_key(entry)
        if hold:
            true_holds.append(key)
            true_hold_entries.append(entry)
            if hold_found(key, entry, found_holds):
                holds_found.append(key)
            continue
        true_moving.append(key)
        if key in found_moving:
            gain = logged_gain(float(entry["gain"]), control, log)
            found = found_moving[key]
            matched.append(_match(key, gain, entry, truth, found, head_final, key not in via))
    return Trial(
        index=index,
        sigma=sigma,
        true_moving=true_moving,
        true_holds=true_holds,
        found_moving=list(found_moving),
        holds_found=holds_found,
        found_holds=sorted(found_holds),
        matched=matched,
        replay_rms=replay_rms,
        seconds=seconds,
        complete=result.complete,
        damped=damped_tasks(scenario, conditioning, _damping_threshold(variant)),
        found_explained={k: t.explained for k, t in found_moving.items()},
        found_evidence={k: t.evidence or "" for k, t in found_moving.items()},
        verdict=result.verdict.state if result.verdict is not None else "",
        records=task_records(result, found_moving, true_moving, true_hold_entries),
        true_stack=describe_truth(scenario),
        found_stack=describe_result(result),
        via_alternative=sorted(via),
        hedged=sum(bool(t.alternatives) for t in found_moving.values()),
    )


def run_generated(
    seed: int,
    index: int,
    generator: str,
    sigmas: Sequence[float] = SIGMAS,
    keep_limits: bool = False,
) -> ScenarioRun:
    """Draw scenario ``index`` of the series ``seed`` (the same draw as for taskrec), run it by
    the third-party ``generator`` (:mod:`taskrec.experiments.third_party`; a generator failure
    is counted as a rejection), then observe, recognize and replay it at every noise level and
    score it against the truth in that generator's conventions."""
    from taskrec.experiments.third_party.generators import generate
    from taskrec.experiments.third_party.job import GeneratorError

    robot = talos()
    started = time.perf_counter()
    scenario = random_scenario(robot, scenario_rng(seed, index), keep_limits=keep_limits)
    try:
        generated = generate(generator, robot, scenario)
    except GeneratorError as exc:
        failed = dict(scenario.rejections) | {f"{generator} failed: {str(exc)[:60]}": 1}
        return ScenarioRun(index, [], scenario.attempts, failed, time.perf_counter() - started)
    made = time.perf_counter() - started
    if not any(task.scored and not task.hold for task in generated.truth):
        # Every moving task was of a kind this controller does not run: nothing to recognize.
        still = dict(scenario.rejections) | {f"no moving task {generator} runs": 1}
        return ScenarioRun(index, [], scenario.attempts, still, made)
    trials, settings = [], ""
    for level, sigma in enumerate(sigmas):
        motion = generated.motion
        if sigma > 0:
            noise = taskrec.EncoderNoise(joints=sigma, seed=noise_seed(seed, index, level))
            motion = taskrec.add_encoder_noise(robot, motion, noise)
        started = time.perf_counter()
        result = taskrec.recognize(robot, motion)
        rms = _replay_rms(robot, result, motion)
        seconds = time.perf_counter() - started
        settings = repr(result.settings)
        trials.append(evaluate_generated(robot, generated, result, rms, index, sigma, seconds))
    return ScenarioRun(index, trials, scenario.attempts, scenario.rejections, made, settings)


def _replay_rms(robot: Robot, result: RecognitionResult, motion: Motion) -> float:
    """The replay's joint RMS [rad], NaN when the recognized stack cannot be replayed (a gain
    the sampling period cannot run, for one)."""
    try:
        return float(taskrec.replay(robot, result, motion).joint_rms)
    except taskrec.TaskrecError:
        return float("nan")


def evaluate_generated(
    robot: Robot,
    generated: Any,
    result: RecognitionResult,
    replay_rms: float,
    index: int,
    sigma: float,
    seconds: float,
) -> Trial:
    """Compare a recognized stack with a generated motion's truth
    (:class:`taskrec.experiments.third_party.job.TrueTask`, frames by alias). A task that only
    regularizes the controller (``scored`` False) is scored neither way: recognized or not, it
    is left out. A true first-order gain at the control period is compared at the motion's
    sampling period (:func:`logged_gain`); a second-order (PD) truth has no gain to compare."""
    from taskrec.experiments.third_party.generators import aliased

    found_moving = {recognized_key(t): t for t in result.tasks if t.moving}
    found_holds = {recognized_key(t) for t in result.tasks if not t.moving}
    true_keys = {task_key(t.kind, aliased(robot, t), t.joints, t.dims) for t in generated.truth}
    found_moving = decoupled_as_truth(found_moving, true_keys)
    true_moving_keys = {
        task_key(t.kind, aliased(robot, t), t.joints, t.dims)
        for t in generated.truth
        if t.scored and not t.hold
    }
    found_moving, via = alternatives_as_truth(robot, found_moving, true_moving_keys)
    log = float(np.median(np.diff(generated.motion.t)))
    true_moving, true_holds, holds_found, matched, lines = [], [], [], [], []
    true_hold_entries: list[dict[str, Any]] = []
    for task in generated.truth:
        key = task_key(task.kind, aliased(robot, task), task.joints, task.dims)
        lines.append(f"{key:<44} " + ("hold" if task.hold else _true_law(task)))
        if not task.scored:
            found_moving.pop(key, None)
            found_holds.discard(key)
        elif task.hold:
            true_holds.append(key)
            entry = {"kind": task.kind, "frames": list(aliased(robot, task))}
            true_hold_entries.append(entry | {"key": key})
            if hold_found(key, entry, found_holds) or placement_held(entry, found_holds):
                holds_found.append(key)
        else:
            true_moving.append(key)
            if key in found_moving:
                found = found_moving[key]
                matched.append(_generated_match(key, task, found, generated, log, key not in via))
    return Trial(
        index=index,
        sigma=sigma,
        true_moving=true_moving,
        true_holds=true_holds,
        found_moving=list(found_moving),
        holds_found=holds_found,
        found_holds=sorted(found_holds),
        matched=matched,
        replay_rms=replay_rms,
        seconds=seconds,
        complete=result.complete,
        found_explained={k: t.explained for k, t in found_moving.items()},
        found_evidence={k: t.evidence or "" for k, t in found_moving.items()},
        verdict=result.verdict.state if result.verdict is not None else "",
        records=task_records(result, found_moving, true_moving, true_hold_entries),
        true_stack=lines,
        found_stack=describe_result(result),
        via_alternative=sorted(via),
        hedged=sum(bool(t.alternatives) for t in found_moving.values()),
    )


def decoupled_parts(pose: RecognizedTask) -> dict[str, RecognizedTask]:
    """The two tasks a decoupled pose is, by key: the frame's world position on all axes and
    its orientation, at the pose's gain and with its target's parts. ``e = [p - p*,
    log3(R*ᵀ R)]`` at one gain is exactly the two tasks of equal gain at one level (placo's
    frame task is these two tasks), and the data cannot tell them apart."""
    frames, target = pose.frames, pose.target or {}
    position = replace(
        pose,
        name=f"position:{frames[0]}",
        kind="position",
        dims=[0, 1, 2],
        target=target.get("translation"),
    )
    orientation = replace(
        pose,
        name=f"orientation:{frames[0]}",
        kind="orientation",
        dims=[],
        target=target.get("rotation"),
    )
    return {recognized_key(position): position, recognized_key(orientation): orientation}


def decoupled_as_truth(
    found: dict[str, RecognizedTask], true_keys: set[str]
) -> dict[str, RecognizedTask]:
    """``found`` (recognized moving tasks by key) in the truth's terms where the two are the
    same task (:func:`decoupled_parts`): a recognized decoupled pose whose truth is its frame's
    position and orientation is those two; a recognized position and orientation of a frame
    whose truth is its decoupled pose, at one gain (the parts' PD rates within the gain
    tolerance), are that pose (the position's fit stands for both)."""
    out = dict(found)
    for key, task in found.items():
        if task.kind == "pose_decoupled" and key not in true_keys:
            parts = decoupled_parts(task)
            if set(parts) & true_keys:
                del out[key]
                out.update(parts)
    for key in [k for k in true_keys if k.startswith("pose_decoupled:") and k not in found]:
        position_key, orientation_key = pose_parts([key.split(":", 1)[1]])
        position, orientation = out.get(position_key), out.get(orientation_key)
        if position is None or orientation is None or not _one_rate(position, orientation):
            continue
        del out[position_key], out[orientation_key]
        target = {"translation": position.target, "rotation": orientation.target}
        out[key] = replace(position, name=key, kind="pose_decoupled", dims=[], target=target)
    return out


#: :func:`candidate_keys` by robot name.
_CANDIDATE_KEYS: dict[str, dict[str, str]] = {}


def candidate_keys(robot: Robot) -> dict[str, str]:
    """The keys (:func:`task_key`) of ``robot``'s default candidates, by candidate name: what a
    result's ``alternatives`` (names) act on."""
    from taskrec.recognition.candidates import default_candidates

    if robot.name not in _CANDIDATE_KEYS:
        _CANDIDATE_KEYS[robot.name] = {
            c.name: task_key(c.kind, c.frames, c.joints, c.dims) for c in default_candidates(robot)
        }
    return _CANDIDATE_KEYS[robot.name]


def alternatives_as_truth(
    robot: Robot, found: dict[str, RecognizedTask], true_moving: set[str]
) -> tuple[dict[str, RecognizedTask], set[str]]:
    """``found`` (recognized moving tasks by key) with each task that is no true moving task,
    and one of whose ``alternatives`` is a true moving task not otherwise found, under that
    alternative's key; and the keys so matched.

    The result lists as alternatives the candidates that explain the same motion as well as
    the one it kept (a relative position of the hands in world axes and in the left hand's,
    while the left hand's orientation is held, differ by a constant rotation): the data cannot
    tell which of them the controller ran, and the entry "A | B" is the right answer when
    either is the truth. One entry matches one true task, or the two a decoupled pose is
    (:func:`decoupled_parts`: "pose | pose_decoupled" of a frame whose truth is its position
    and orientation at one gain, placo's frame task), the alternative that matches the most.
    Its target is in the kept candidate's convention, so it is not compared."""
    keys = candidate_keys(robot)
    out, via = dict(found), set()
    for key, task in found.items():
        if key in true_moving:
            continue
        options = [_alternative_keys(keys.get(name), true_moving) for name in task.alternatives]
        options = [match for match in options if match and not any(k in out for k in match)]
        if options:
            matches = max(options, key=len)  # a decoupled pose before one of its parts
            del out[key]
            out.update(dict.fromkeys(matches, task))
            via.update(matches)
    return out, via


def _alternative_keys(alternative: str | None, true_moving: set[str]) -> list[str]:
    """The true moving tasks (keys) an alternative (by key) stands for: itself, or the two
    parts of a decoupled pose (its frame's position on all axes and its orientation,
    :func:`decoupled_parts`) when both are; none otherwise."""
    if alternative in true_moving:
        return [alternative]
    if alternative is None or not alternative.startswith("pose_decoupled:"):
        return []
    parts = pose_parts([alternative.split(":", 1)[1]])
    return parts if all(part in true_moving for part in parts) else []


def _one_rate(a: RecognizedTask, b: RecognizedTask) -> bool:
    """True when two recognized tasks have one rate (a PD's natural frequency, else the
    gain) and damping ratio, within :data:`GAIN_TOLERANCE`."""
    rate_a = a.rate if a.rate is not None else a.gain
    rate_b = b.rate if b.rate is not None else b.gain
    if rate_a is None or rate_b is None:
        return False
    ratio_a, ratio_b = a.damping_ratio or 0.0, b.damping_ratio or 0.0
    close = abs(rate_a - rate_b) <= GAIN_TOLERANCE * max(rate_a, rate_b)
    return close and abs(ratio_a - ratio_b) <= GAIN_TOLERANCE * max(ratio_a, ratio_b, 1.0)


def _true_law(task: Any) -> str:
    """A true moving task's law: its gain, or its PD gains, level and weight."""
    where = f"(level {task.level}, weight {task.weight:g})"
    if task.gain is not None:
        return f"gain {task.gain:5.2f} {where}"
    if task.stiffness is not None and task.damping is not None:
        return f"Kp {task.stiffness:.2f} Kd {task.damping:.2f} {where}"
    return f"no gain {where}"


def _generated_match(
    key: str,
    task: Any,
    found: RecognizedTask,
    generated: Any,
    log: float,
    compare_target: bool = True,
) -> MatchedTask:
    """A matched true task's gain error (first-order truths) and target errors (left out when
    not ``compare_target``: a task found as an alternative, in another convention)."""
    gain_error = None
    if task.gain is not None and found.gain is not None:
        gain = logged_gain(task.gain, generated.control_period, log)
        gain_error = abs(found.gain - gain) / gain
    elif task.stiffness is not None and found.rate is not None and found.damping_ratio:
        # A PD truth (a continuous law, integrated finely): the worse of the errors of the
        # continuous Kp = rate² and Kd = 2 ζ rate (a first-order answer has neither).
        stiffness, damping = found.rate**2, 2.0 * found.damping_ratio * found.rate
        gain_error = max(
            abs(stiffness - task.stiffness) / task.stiffness,
            abs(damping - task.damping) / task.damping,
        )
    position, angle = None, None
    if not compare_target:
        return MatchedTask(key, gain_error, None, None)
    try:
        kind = "pose" if task.kind == "frame" else task.kind
        position, angle = target_errors(kind, {"target": task.target}, found, np.zeros(3))
    except (KeyError, TypeError, ValueError):
        pass  # a target in a convention the recognized task does not report
    return MatchedTask(key, gain_error, position, angle if task.kind != "frame" else None)


def damped_tasks(
    scenario: RandomScenario,
    conditioning: dict[str, float] | None = None,
    threshold: float = DAMPING_THRESHOLD,
) -> dict[str, float]:
    """True moving tasks whose ``J_i P_{i-1}`` has a singular value below the controller's
    damping ``threshold`` somewhere along the motion: key -> that smallest singular value
    (``conditioning``: per task name, the scenario's own when None)."""
    conditioning = scenario.conditioning if conditioning is None else conditioning
    out = {}
    for entry in scenario.moving_entries:
        value = conditioning.get(entry["name"], np.inf)
        if value < threshold:
            out[entry_key(entry)] = value
    return out


def _damping_threshold(variant: ControllerVariant) -> float:
    """Singular value [task units/rad] below which ``variant`` damps (0 when it does not)."""
    return variant.damping_threshold if variant.damping > 0 else 0.0


def _head_final(robot: Robot, motion: Motion) -> np.ndarray:
    data = robot.compute_kinematics(motion.q[-1], robot.model.createData())
    return data.oMf[robot.frame_id("head")].translation.copy()


def _match(
    key: str,
    gain: float,
    entry: dict[str, Any],
    truth: dict[str, Any],
    found: RecognizedTask,
    head_final: np.ndarray,
    compare_target: bool = True,
) -> MatchedTask:
    """``gain`` [1/s] is the true gain at the motion's sampling period; the target is left
    out when not ``compare_target`` (a task found as an alternative, in another convention)."""
    gain_error = None if found.gain is None else abs(found.gain - gain) / gain
    if not compare_target:
        return MatchedTask(key, gain_error, None, None)
    position, angle = target_errors(entry["kind"], truth, found, head_final)
    return MatchedTask(key, gain_error, position, angle)


def describe_truth(scenario: RandomScenario) -> list[str]:
    """One line per true task: priority, key, gain or hold, offset or point, conditioning."""
    lines = []
    for level, (entry, hold) in enumerate(zip(scenario.entries, scenario.holds, strict=True), 1):
        what = "hold" if hold else f"gain {entry['gain']:5.2f}"
        if "offset" in entry:
            what += f"  offset {_compact(entry['offset'])}"
        if "point" in entry:
            what += f"  point {_compact(entry['point'])}"
        cond = scenario.conditioning.get(entry["name"], np.inf)
        lines.append(f"{level}. {entry_key(entry):<44} {what}  min σ(JP) {cond:.3f}")
    return lines


def describe_result(result: RecognitionResult) -> list[str]:
    """One line per recognized task, then the stop criterion and the remaining motion, then
    the verdict (with the posture regularizer the motion left follows, if any)."""
    lines = []
    for task in result.tasks:
        if task.moving:
            what = f"gain {task.gain:5.2f} ({task.estimate}) 1-R² {task.score:.1e}"
        else:
            what = "hold"
        alternatives = "".join(f" | {name}" for name in task.alternatives)
        lines.append(
            f"p{task.priority} {recognized_key(task) + alternatives:<44} {what}"
            f"  explained {task.explained:.4f}  selected #{task.selected}"
        )
    lines.append(
        f"stop: {result.stop.get('criterion')}; remaining {result.remaining_motion[-1]:.2e} "
        f"(threshold {result.stop.get('threshold', float('nan')):.2e}); "
        f"complete {result.complete}; contacts {result.contacts}"
    )
    regularizer = result.stop.get("regularizer")
    lines.append(
        f"verdict: {result.verdict.state}"
        + (f"; posture regularizer {_regularizer_text(regularizer)}" if regularizer else "")
    )
    return lines


def _regularizer_text(regularizer: dict[str, Any]) -> str:
    """The posture regularizer of a result's stop: what it explains, and its PD gains."""
    text = f"explains {regularizer['explained']:.2e}"
    if "kp" in regularizer:
        text += f", Kp {regularizer['kp']:.3f} Kd {regularizer['kd']:.3f}"
    return text


def _compact(value: Any) -> str:
    """A vector (or a dict of vectors) printed with 3 decimals."""
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k[0]}: {_compact(v)}" for k, v in value.items()) + "}"
    return "[" + ", ".join(f"{x:+.3f}" for x in np.asarray(value, dtype=float)) + "]"


# --- summary -----------------------------------------------------------------------------------


@dataclass
class Summary:
    """The metrics of one noise level over all scenarios (module doc)."""

    sigma: float
    scenarios: int
    true_moving: int
    found_moving: int
    precision: float
    recall: float
    holds: int
    holds_found: int
    gain_error: float
    position_error: float
    angle_error: float
    replay_rms: float
    seconds: float
    max_seconds: float
    misrecognized: int
    matched: int = 0
    tails: dict[str, tuple[float, float]] = field(default_factory=dict)

    @property
    def hold_recall(self) -> float:
        return self.holds_found / self.holds if self.holds else float("nan")


def summarize(trials: Sequence[Trial]) -> Summary:
    """Micro-averaged precision and recall, medians of the errors, over ``trials`` (one σ)."""
    matched = [m for t in trials for m in t.matched]
    true_moving = sum(len(t.true_moving) for t in trials)
    found_moving = sum(len(t.found_moving) for t in trials)
    return Summary(
        sigma=trials[0].sigma,
        scenarios=len(trials),
        true_moving=true_moving,
        found_moving=found_moving,
        precision=len(matched) / found_moving if found_moving else float("nan"),
        recall=len(matched) / true_moving if true_moving else float("nan"),
        holds=sum(len(t.true_holds) for t in trials),
        holds_found=sum(len(t.holds_found) for t in trials),
        gain_error=_median(m.gain_error for m in matched),
        position_error=_median(m.position_error for m in matched),
        angle_error=_median(m.angle_error for m in matched),
        replay_rms=_median(t.replay_rms for t in trials),
        seconds=_median(t.seconds for t in trials),
        max_seconds=max(t.seconds for t in trials),
        misrecognized=sum(t.misrecognized for t in trials),
        matched=len(matched),
        tails={
            "gain": _tail(m.gain_error for m in matched),
            "position": _tail(m.position_error for m in matched),
            "angle": _tail(m.angle_error for m in matched),
        },
    )


def _tail(values: Iterable[float | None]) -> tuple[float, float]:
    """``(90th percentile, largest)`` of the present values (NaN when none)."""
    present = [v for v in values if v is not None]
    if not present:
        return float("nan"), float("nan")
    return float(np.percentile(present, 90)), float(max(present))


def wilson_interval(successes: int, trials: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a proportion ``successes / trials`` (95 % for the default
    ``z``); ``(nan, nan)`` when ``trials`` is 0. Precision and recall count tasks, which are
    not independent draws within a scenario, so the interval is indicative."""
    if trials <= 0:
        return float("nan"), float("nan")
    p = successes / trials
    denominator = 1.0 + z * z / trials
    center = (p + z * z / (2 * trials)) / denominator
    half = z / denominator * np.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials))
    return float(max(0.0, center - half)), float(min(1.0, center + half))


def _median(values: Iterable[float | None]) -> float:
    present = [v for v in values if v is not None and not math.isnan(v)]
    return statistics.median(present) if present else float("nan")


@dataclass(frozen=True)
class Target:
    """A benchmark target: ``metric(summary) <op> bound`` for the noise levels ``sigmas``."""

    label: str
    metric: Callable[[Summary], float]
    bound: float
    at_least: bool
    sigmas: tuple[float, ...]
    unit: str = ""

    def met(self, summary: Summary) -> bool:
        value = self.metric(summary)
        return bool(value >= self.bound if self.at_least else value <= self.bound)


_LOW_NOISE = (0.0, 1e-4)
TARGETS = (
    Target("precision", lambda s: s.precision, 0.98, True, _LOW_NOISE),
    Target("recall", lambda s: s.recall, 0.98, True, _LOW_NOISE),
    Target("median gain error", lambda s: s.gain_error, 0.02, False, _LOW_NOISE),
    Target("median target error", lambda s: s.position_error, 5e-3, False, _LOW_NOISE, " m"),
    Target("median target error", lambda s: s.angle_error, 0.02, False, _LOW_NOISE, " rad"),
    Target("median replay RMS", lambda s: s.replay_rms, 1e-2, False, _LOW_NOISE, " rad"),
    Target("precision", lambda s: s.precision, 0.9, True, (1e-3,)),
    Target("recall", lambda s: s.recall, 0.9, True, (1e-3,)),
)
#: The targets of the other-controllers protocol, per generator: precision and recall (their
#: lower 95 % bound printed beside), and the gain and position-target errors' medians and 90th
#: percentiles at every σ.
PROTOCOL_TARGETS = (
    Target("precision", lambda s: s.precision, 0.97, True, _LOW_NOISE),
    Target("recall", lambda s: s.recall, 0.97, True, _LOW_NOISE),
    Target("precision", lambda s: s.precision, 0.9, True, (1e-3,)),
    Target("recall", lambda s: s.recall, 0.9, True, (1e-3,)),
    Target("median gain error", lambda s: s.gain_error, 0.01, False, SIGMAS),
    Target("p90 gain error", lambda s: s.tails["gain"][0], 0.05, False, SIGMAS),
    Target("median target error", lambda s: s.position_error, 5e-3, False, SIGMAS, " m"),
    Target("p90 target error", lambda s: s.tails["position"][0], 0.02, False, SIGMAS, " m"),
)


def lower_bound(target: Target, summary: Summary) -> float | None:
    """The lower end of the 95 % Wilson interval of a precision or recall target's value."""
    if target.label == "precision":
        return wilson_interval(summary.matched, summary.found_moving)[0]
    if target.label == "recall":
        return wilson_interval(summary.matched, summary.true_moving)[0]
    return None


# --- printing ----------------------------------------------------------------------------------


def print_table(summaries: Sequence[Summary]) -> None:
    header = (
        f"{'σ [rad]':>8} {'scen.':>5} {'moving':>6} {'prec.':>6} {'recall':>6} "
        f"{'holds found':>12} {'gain err':>8} {'target [mm]':>11} {'target [rad]':>12} "
        f"{'replay RMS':>10} {'s/scen.':>7} {'max s':>6} {'wrong':>5}"
    )
    print(header)
    print("-" * len(header))
    for s in summaries:
        print(
            f"{s.sigma:>8.0e} {s.scenarios:>5} {s.true_moving:>6} {s.precision:>6.3f} "
            f"{s.recall:>6.3f} {f'{s.holds_found}/{s.holds}':>7} {s.hold_recall:>4.2f} "
            f"{s.gain_error * 100:>7.3f}% {s.position_error * 1e3:>11.3f} "
            f"{s.angle_error:>12.2e} {s.replay_rms:>10.2e} {s.seconds:>7.2f} "
            f"{s.max_seconds:>6.2f} {s.misrecognized:>5}"
        )


def print_intervals(summaries: Sequence[Summary]) -> None:
    """Precision and recall with their 95 % Wilson intervals, and the error tails: median,
    90th percentile and worst of the gain error and of the target errors (matched tasks)."""
    header = (
        f"{'σ [rad]':>8} {'prec. [95% CI]':>22} {'recall [95% CI]':>22}   "
        f"{'gain err % med/p90/max':>24} {'target mm med/p90/max':>24} "
        f"{'target rad med/p90/max':>27}"
    )
    print(header)
    print("-" * len(header))
    for s in summaries:
        p_lo, p_hi = wilson_interval(s.matched, s.found_moving)
        r_lo, r_hi = wilson_interval(s.matched, s.true_moving)
        gain, position, angle = s.tails["gain"], s.tails["position"], s.tails["angle"]
        print(
            f"{s.sigma:>8.0e} {s.precision:>6.3f} [{p_lo:.3f}, {p_hi:.3f}] "
            f"{s.recall:>6.3f} [{r_lo:.3f}, {r_hi:.3f}]   "
            f"{_triple(s.gain_error, gain, 100, '.3f'):>24} "
            f"{_triple(s.position_error, position, 1e3, '.3f'):>24} "
            f"{_triple(s.angle_error, angle, 1.0, '.1e'):>27}"
        )


def markdown_rows(generator: str, trials: Sequence[Trial], scored: int) -> list[str]:
    """The README table's rows of one generator: per σ, precision and recall with their 95 %
    intervals, the gain and target errors (median / 90th percentile / worst), and how many
    motions each verdict got (explained / partial / unexplained)."""
    rows = []
    for k, sigma in enumerate(SIGMAS):
        at = [t for t in trials if t.sigma == sigma]
        s = summarize(at)
        p_lo, p_hi = wilson_interval(s.matched, s.found_moving)
        r_lo, r_hi = wilson_interval(s.matched, s.true_moving)
        verdicts = "/".join(
            str(sum(t.verdict == v for t in at)) for v in ("explained", "partial", "unexplained")
        )
        name = f"{generator} ({scored})" if k == 0 else generator
        rows.append(
            f"| {name} | {sigma:g} | {s.precision:.3f} [{p_lo:.3f}, {p_hi:.3f}] | "
            f"{s.recall:.3f} [{r_lo:.3f}, {r_hi:.3f}] | "
            f"{_triple(s.gain_error, s.tails['gain'], 100, '.3g').replace('/', ' / ')} | "
            f"{_triple(s.position_error, s.tails['position'], 1e3, '.3g').replace('/', ' / ')} | "
            f"{verdicts} |"
        )
    return rows


#: The header of :func:`markdown_rows`'s table.
MARKDOWN_HEADER = [
    "| generator (motions) | σ [rad] | precision [95 % CI] | recall [95 % CI] | gain error [%] "
    "| target error [mm] | explained / partial / unexplained |",
    "|---|---|---|---|---|---|---|",
]


def write_markdown(path: str, generator: str, trials: Sequence[Trial], scored: int) -> None:
    """Append the generator's rows to the markdown table in ``path`` (its header first when the
    file is new or empty), for ``benchmarks/readme_tables.py``."""
    with open(path, "a", encoding="utf-8") as out:
        if out.tell() == 0:
            out.write("\n".join(MARKDOWN_HEADER) + "\n")
        out.write("\n".join(markdown_rows(generator, trials, scored)) + "\n")


def _triple(median: float, tail: tuple[float, float], scale: float, spec: str) -> str:
    """``median/p90/max`` scaled by ``scale``, each formatted with ``spec``."""
    return "/".join(format(v * scale, spec) for v in (median, *tail))


def print_targets(
    columns: Sequence[tuple[str, Sequence[Summary]]],
    targets: Sequence[Target] = TARGETS,
    title: str = "Targets:",
) -> None:
    """The targets with PASS/FAIL, one value/verdict column per ``(label, summaries)``, a
    precision's or recall's lower 95 % bound in brackets."""
    head = "".join(f"{label:>30}" for label, _ in columns)
    print(f"{title:<48}{head}")
    for target in targets:
        for sigma in target.sigmas:
            op = "≥" if target.at_least else "≤"
            goal = f"{op} {target.bound:g}{target.unit}"
            line = f"  σ = {sigma:<6g} {target.label:<20} {goal:<14}"
            for _, summaries in columns:
                found = [s for s in summaries if s.sigma == sigma]
                if not found:
                    line += f"{'-':>30}"
                    continue
                verdict = "PASS" if target.met(found[0]) else "FAIL"
                low = lower_bound(target, found[0])
                bound = f" [{low:.3f}]" if low is not None else ""
                line += f"{target.metric(found[0]):>16.4g}{bound:>9} {verdict}"
            print(line)


def print_recall_by_kind(trials: Sequence[Trial]) -> None:
    for sigma in SIGMAS:
        level = [t for t in trials if t.sigma == sigma]
        truth: Counter[str] = Counter()
        found: Counter[str] = Counter()
        for t in level:
            truth.update(k.split(":")[0].split("[")[0] for k in t.true_moving)
            found.update(m.key.split(":")[0].split("[")[0] for m in t.matched)
        parts = [f"{kind} {found[kind]}/{truth[kind]}" for kind in sorted(truth)]
        print(f"  σ = {sigma:<6g} " + ", ".join(parts))


def write_records(path: str, trials: Sequence[Trial], split: str, generator: str) -> None:
    """Append the trials' task records to ``path`` as JSON lines, with split, generator, σ and
    scenario."""
    with open(path, "a", encoding="utf-8") as out:
        for trial in trials:
            for record in trial.records:
                where = {"split": split, "generator": generator, "sigma": trial.sigma}
                out.write(json.dumps(where | {"index": trial.index} | record) + "\n")


def print_verdicts(trials: Sequence[Trial]) -> None:
    """Per σ: how many motions each verdict got, the precision of the recognized moving tasks
    by their evidence, and precision and recall counting only the tasks with evidence."""
    print(f"{'σ [rad]':>8} {'explained':>9} {'partial':>7} {'unexpl.':>7}   precision by evidence")
    for sigma in SIGMAS:
        at = [t for t in trials if t.sigma == sigma]
        states = [sum(t.verdict == s for t in at) for s in ("explained", "partial", "unexplained")]
        by_kind = []
        for evidence in ("model", "law", "none"):
            found = [(t, k) for t in at for k, e in t.found_evidence.items() if e == evidence]
            true = sum(k in t.true_moving for t, k in found)
            by_kind.append(f"{evidence} {true}/{len(found)}")
        supported = [(t, k) for t in at for k, e in t.found_evidence.items() if e != "none"]
        true = sum(k in t.true_moving for t, k in supported)
        total = sum(len(t.true_moving) for t in at)
        with_evidence = f"with evidence: P {true / max(len(supported), 1):.3f} R {true / total:.3f}"
        print(
            f"{sigma:8.0e} {states[0]:>9} {states[1]:>7} {states[2]:>7}   "
            f"{', '.join(by_kind)}; {with_evidence}"
        )


def print_alternative_matches(trials: Sequence[Trial]) -> None:
    """Per σ: how many recognized moving entries list alternatives, and how many of the true
    moving tasks found were an alternative of the entry the result kept
    (:func:`alternatives_as_truth`)."""
    for sigma in SIGMAS:
        at = [t for t in trials if t.sigma == sigma]
        via = sum(len(t.via_alternative) for t in at)
        found = sum(len(t.matched) for t in at)
        hedged = sum(t.hedged for t in at)
        entries = sum(len(t.found_moving) for t in at)
        print(
            f"  σ = {sigma:<6g} {hedged} of {entries} moving entries list alternatives; {via} of "
            f"the {found} true moving tasks found were an alternative"
        )


def hints(trial: Trial) -> list[str]:
    """Recurring patterns of misrecognition seen in ``trial`` (for reading ``--failures``)."""
    missing = set(trial.true_moving) - set(trial.found_moving)
    extra = set(trial.found_moving) - set(trial.true_moving)
    out = []
    if trial.damped:
        damped = ", ".join(f"{k} ({v:.3f})" for k, v in trial.damped.items())
        out.append(f"controller damps {damped}")
    for key in sorted(missing):
        if key.startswith("pose:"):
            if set(pose_parts([key.split(":")[1]])) <= extra:
                out.append(f"{key} split into position + orientation")
    if "gaze:head" in missing and "orientation:head" in extra:
        out.append("gaze:head recognized as orientation:head")
    relative = "relative_position:left_hand,right_hand[012]"
    hands = {task_key("position", [h], [], None) for h in ("left_hand", "right_hand")}
    if relative in missing and extra & hands:
        out.append("relative position of the hands recognized as hand position(s)")
    for key in sorted(missing & set(trial.found_holds)):
        out.append(f"moving {key} recognized as a hold")
    for key in sorted(extra & set(trial.true_holds)):
        out.append(f"hold {key} recognized as moving")
    small = [k for k in sorted(extra) if trial.found_explained.get(k, 1.0) < SMALL_SHARE]
    if small:
        out.append(f"small extra task(s) {small} (each < {SMALL_SHARE:.1%} of the motion)")
    return out


def print_failures(trials: Sequence[Trial]) -> None:
    bad = [t for t in trials if t.misrecognized or t.inaccurate]
    print(f"\nMisrecognized or inaccurate trials: {len(bad)}")
    for t in bad:
        what = "MISRECOGNIZED" if t.misrecognized else "INACCURATE"
        print(f"\n#{t.index} σ = {t.sigma:g}: {what}  (replay RMS {t.replay_rms:.2e} rad)")
        missing = sorted(set(t.true_moving) - set(t.found_moving))
        extra = sorted(set(t.found_moving) - set(t.true_moving))
        missed_holds = sorted(set(t.true_holds) - set(t.holds_found))
        if missing or extra or missed_holds:
            print(f"  missing {missing}  extra {extra}  missed holds {missed_holds}")
        for hint in hints(t):
            print(f"  hint: {hint}")
        print("  true stack:")
        for line in t.true_stack:
            print("    " + line)
        print("  recognized:")
        for line in t.found_stack:
            print("    " + line)
        for m in t.matched:
            if m.inaccurate:
                gain = "none" if m.gain_error is None else f"{m.gain_error * 100:.2f} %"
                position = _with_unit(m.position_error, 1e3, "mm")
                angle = _with_unit(m.angle_error, 1.0, "rad")
                print(f"  inaccurate {m.key}: gain error {gain}, target error {position} {angle}")


def _with_unit(value: float | None, scale: float, unit: str) -> str:
    """``value · scale`` followed by ``unit``, or nothing for None."""
    return "" if value is None else f"{value * scale:.4g} {unit}"


def print_generation(runs: Sequence[ScenarioRun]) -> None:
    rejections: Counter[str] = Counter()
    for run in runs:
        rejections.update(run.rejections)
    draws = sum(run.attempts for run in runs)
    seconds = sum(run.seconds for run in runs)
    print(
        f"Scenarios: {len(runs)} kept of {draws} drawn ({seconds:.1f} s of generation); "
        f"rejected: {dict(rejections) or 'none'}"
    )


# --- main --------------------------------------------------------------------------------------


def run(
    count: int,
    seed: int,
    jobs: int,
    undamped: bool = False,
    variant: ControllerVariant = DEFAULT_VARIANT,
    generator: str = "taskrec",
    keep_limits: bool = False,
) -> list[ScenarioRun]:
    """Run scenarios ``0 .. count-1`` of the series ``seed``, made by ``generator`` (taskrec
    under ``variant``, or a third-party one), on ``jobs`` processes."""
    indices = list(range(count))
    if generator != "taskrec":
        third = [[seed] * count, indices, [generator] * count, [SIGMAS] * count]
        return _mapped(run_generated, [*third, [keep_limits] * count], jobs)
    ours = [[seed] * count, indices, [undamped] * count, [SIGMAS] * count, [variant] * count]
    return _mapped(run_scenario, [*ours, [keep_limits] * count], jobs)


def _mapped(
    function: Callable[..., ScenarioRun], columns: list[list[Any]], jobs: int
) -> list[ScenarioRun]:
    """``function`` over the rows of ``columns``, on ``jobs`` processes."""
    if jobs <= 1:
        return [function(*row) for row in zip(*columns, strict=True)]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(function, *columns))


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--scenarios",
        type=int,
        default=None,
        help=f"default {FULL_SCENARIOS} (dev), {TEST_SCENARIOS} (test)",
    )
    parser.add_argument(
        "--seed", type=int, default=None, help=f"dev series (default {DEV_SEED}, < {TEST_SEED})"
    )
    parser.add_argument("--split", default="dev", help="dev (default) or test")
    parser.add_argument(
        "--generator", default="taskrec", help=f"one of {', '.join(GENERATORS)} (default taskrec)"
    )
    parser.add_argument("--quick", action="store_true", help=f"{QUICK_SCENARIOS} scenarios")
    parser.add_argument("--failures", action="store_true", help="print misrecognized scenarios")
    parser.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    parser.add_argument(
        "--undamped", action="store_true", help="only scenarios where no moving task is damped"
    )
    defaults = ControllerVariant()
    parser.add_argument("--damping", type=float, default=defaults.damping, help="taskrec: μ0")
    parser.add_argument(
        "--damping-threshold",
        type=float,
        default=defaults.damping_threshold,
        help="taskrec: singular value below which the generator damps",
    )
    parser.add_argument(
        "--control-period", type=float, default=None, help="taskrec: control period [s]"
    )
    parser.add_argument("--log-period", type=float, default=None, help="taskrec: logged period [s]")
    parser.add_argument(
        "--velocity-limits", action="store_true", help="taskrec: clamp joint velocities too"
    )
    parser.add_argument(
        "--markdown",
        help="append the README table's rows of this run to this file "
        "(benchmarks/readme_tables.py puts them in the README)",
    )
    parser.add_argument(
        "--records",
        help="append one JSON line per recognized task (evidence, confidence, true) to this file, "
        "for benchmarks/calibration.py",
    )
    parser.add_argument(
        "--keep-limits",
        action="store_true",
        help="keep (and score) draws whose motion reaches a joint limit instead of drawing again",
    )
    return parser


def protocol(args: argparse.Namespace) -> tuple[int, int, ControllerVariant]:
    """``(scenario count, seed series, controller variant)`` of the command line, or
    :class:`SystemExit` with a one-line message."""
    if args.split not in ("dev", "test"):
        raise SystemExit(f"unknown split '{args.split}': use dev or test")
    if args.generator not in GENERATORS:
        raise SystemExit(f"unknown generator '{args.generator}': one of {', '.join(GENERATORS)}")
    if args.split == "test":
        if args.seed is not None:
            raise SystemExit(f"the test split's seed series is frozen ({TEST_SEED}); no --seed")
        seed, default_count = TEST_SEED, TEST_SCENARIOS
    else:
        seed = DEV_SEED if args.seed is None else args.seed
        if seed >= TEST_SEED:
            raise SystemExit(f"dev seeds are below {TEST_SEED} (the test series)")
        default_count = FULL_SCENARIOS
    count = args.scenarios or (QUICK_SCENARIOS if args.quick else default_count)
    variant = ControllerVariant(
        damping=args.damping,
        damping_threshold=args.damping_threshold,
        control_period=args.control_period,
        log_period=args.log_period,
        velocity_limits=args.velocity_limits,
    )
    return count, seed, variant


def print_frozen(
    args: argparse.Namespace,
    count: int,
    seed: int,
    variant: ControllerVariant,
    runs: Sequence[ScenarioRun],
    generator: str = "taskrec",
) -> None:
    """The frozen protocol: split, seeds, generator and the recognition settings used."""
    used = sorted({r.settings for r in runs if r.settings})
    print(f"Split: {args.split} (seed series {seed}, scenarios 0..{count - 1}); σ = {SIGMAS}")
    described = variant.describe(DT) if generator == "taskrec" else THIRD_PARTY_RATES[generator]
    kept = "; draws reaching joint limits kept" if args.keep_limits else ""
    print(f"Generator: {generator}: {described}{kept}")
    for settings in used:
        print(f"Recognition (defaults, told nothing of the generator): {settings}")
    if args.split == "test":
        print("Test split: report only; nothing is to be tuned on these figures.")
    print()


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    count, seed, variant = protocol(args)
    names = [g for g in GENERATORS if g != "all"] if args.generator == "all" else [args.generator]
    for generator in names:
        report(args, generator, count, seed, variant)
    return 0


def report(
    args: argparse.Namespace, generator: str, count: int, seed: int, variant: ControllerVariant
) -> None:
    """Run and print the benchmark of one generator (module doc)."""
    started = time.perf_counter()
    runs = run(count, seed, args.jobs, args.undamped, variant, generator, args.keep_limits)
    trials = [t for r in runs for t in r.trials]
    summaries = [summarize([t for t in trials if t.sigma == s]) for s in SIGMAS]
    print_frozen(args, count, seed, variant, runs, generator)
    scored = len([r for r in runs if r.trials])
    print(
        f"Recognition on {scored} random Talos scenarios made by {generator} (seed {seed}; "
        f"4 s, both feet fixed, 2-6 tasks drawn), default candidates, contacts detected:\n"
    )
    print_table(summaries)
    print()
    print_intervals(summaries)
    undamped = [t for t in trials if not t.damped]
    count_undamped = len(undamped) // len(SIGMAS)
    columns = [(f"all {scored}", summaries)]
    if generator == "taskrec":
        threshold = _damping_threshold(variant)
        print(
            f"\nThe {count_undamped} scenarios where the controller damps no moving task "
            f"(σ_min(J_i P_i-1) ≥ {threshold:g} all along):"
        )
        if undamped and count_undamped < count:
            subset = [summarize([t for t in undamped if t.sigma == s]) for s in SIGMAS]
            print_table(subset)
            print()
            print_intervals(subset)
            columns.append((f"undamped {count_undamped}", subset))
    print("\nVerdicts, and the recognized moving tasks by evidence (true / found):")
    print_verdicts(trials)
    print("\nTrue tasks found as an alternative of the entry kept (a tie the data cannot break):")
    print_alternative_matches(trials)
    print("\nCalibration of the confidence (share true among recognized tasks at or above p):")
    print("\n".join(calibration_lines([r for t in trials for r in t.records])))
    if args.records:
        write_records(args.records, trials, args.split, generator)
    if args.markdown:
        write_markdown(args.markdown, generator, trials, scored)
    print("\nRecall by kind (true moving tasks found / true):")
    print_recall_by_kind(trials)
    print()
    print_targets(columns)
    print()
    print_targets(columns, PROTOCOL_TARGETS, "Targets of the other-controllers protocol:")
    print()
    print_generation(runs)
    if args.failures:
        print_failures(trials)
    elapsed = time.perf_counter() - started
    print(f"\nTotal: {elapsed:.1f} s wall clock with {args.jobs} worker(s).\n")


if __name__ == "__main__":
    raise SystemExit(main())
