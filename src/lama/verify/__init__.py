"""Running programs and judging them (DESIGN.md layer 11, ``verify``).

:mod:`lama.verify.trial`: one trial, a LLAMA program on a cell with goals,
from one seed's draw of the cell's declared uncertainty to a frozen
:class:`~lama.verify.trial.TrialResult`.  ``lama run``, the Inoue campaign
(benchmarks/campaign_inoue.py) and the tests all run programs through it; the
Monte Carlo verification (``lama verify``, ROADMAP) stands on it.
"""

from lama.verify.trial import Goal, GoalVerdict, Outcome, Trial, TrialResult, run_trial

__all__ = ["Goal", "GoalVerdict", "Outcome", "Trial", "TrialResult", "run_trial"]
