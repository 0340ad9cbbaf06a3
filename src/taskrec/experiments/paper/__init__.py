"""The experiments of Hak, Mansard & Stasse (Humanoids 2010) on Talos, as figures.

:func:`run_paper` simulates the three shipped paper scenarios, observes them through noisy
encoders, recognizes their tasks and writes one PNG per figure of the paper plus ``summary.json``:

* ``fig2_left_hand_paths.png``: the left hand's 3-D path in the look-alike "no task" and "task"
  motions (section III.B);
* ``fig3_remaining_motion.png``: ``‖P q̇(t)‖`` once the motion is projected into the null space of
  the contacts and of the right-hand position task: about 0 for "no task", not for "task";
* ``fig4_right_hand_fit.png`` / ``fig5_left_hand_fit.png``: the exponential model (eq. 6) fitted
  to the noisy right / left hand trajectory of the right-hand reach (experiment 1, section IV.A):
  the controlled right hand fits, the dragged left hand does not early on;
* ``fig6_left_hand_fit_scale.png``: the same fit for the left hand of the scale test (IV.B);
* ``fig7_successive_projections.png``: ``‖P_i q̇(t)‖`` after each successive projection into the
  null space of the tasks recognized in the scale test, down to the noise.

Modules, in the order of the run: :mod:`~taskrec.experiments.paper.run` (the entry point and the
experiments), :mod:`~taskrec.experiments.paper.data` (what is computed),
:mod:`~taskrec.experiments.paper.projections` (fig. 2, 3 and 7's numbers),
:mod:`~taskrec.experiments.paper.fits` (fig. 4-6's), :mod:`~taskrec.experiments.paper.figures`
(one ``fig_*`` module per figure, matplotlib imported only when drawing, the user's backend left
alone) and :mod:`~taskrec.experiments.paper.summary`.
"""

from __future__ import annotations

from taskrec.experiments.paper.figures import FIGURES
from taskrec.experiments.paper.run import SUMMARY, run_paper

__all__ = ["FIGURES", "SUMMARY", "run_paper"]
