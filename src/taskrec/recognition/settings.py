"""The thresholds of recognition, in one frozen dataclass (how each is used:
:mod:`taskrec.recognition`)."""

from __future__ import annotations

from dataclasses import dataclass, field

from taskrec.control.controller import SolverSettings


@dataclass(frozen=True)
class RecognitionSettings:
    """Thresholds of recognition (see the module doc for how each one is used).

    Attributes:
        significance: ``κ``, multiple of the noise-only energy a share must exceed.
        floor: ``ε``, share of the motion's energy below which remaining motion is insignificant.
        moving_snr: A feature moves when its RMS variation exceeds this many noise σ
            (plus ``resolution``).
        resolution: Smallest feature variation that counts as motion [m, rad].
        feasibility: Share of a task's own velocity its controller-law residual may reach for
            the task to count as following the law (nonlinearity of Lie-group errors).
        window: Savitzky–Golay window for the velocities (None: chosen from the noise).
        decision_step: Recognition decides on samples this far apart [s] (the velocities are
            estimated from every sample first, and a piece keeps at least 40 samples). Every
            sample obeys the control law, and an exponential of time constant 0.1 s or more
            (gains up to 10 s⁻¹) is still sampled every half time constant: on the 50
            scenarios of ``benchmarks/recognition.py`` precision and recall stay within 0.015
            of deciding on every sample, at 5 times less work (0 decides on every sample).
        controller: Damping law of the controller that produced the motion (taskrec's own by
            default); a motion of an undamped controller is the same with ``damping=0``.
    """

    significance: float = 3.0
    floor: float = 2e-3
    moving_snr: float = 5.0
    resolution: float = 1e-4
    feasibility: float = 1e-5
    window: int | None = None
    decision_step: float = 0.05
    controller: SolverSettings = field(default_factory=SolverSettings)
