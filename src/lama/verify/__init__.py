"""Running programs and judging them (DESIGN.md layer 11, ``verify``).

:mod:`lama.verify.trial`: one trial, a LLAMA program on a cell with goals,
from one seed's draw of the cell's declared uncertainty to a frozen
:class:`~lama.verify.trial.TrialResult`.  ``lama run``, the Inoue campaign
(benchmarks/campaign_inoue.py) and the tests all run programs through it.
:mod:`lama.verify.campaign`: the Monte Carlo verification (``lama verify``,
docs/verify.md), many seeds of it in a process pool or on Ray, logged, resumed
and summarised with :mod:`lama.verify.stats`' intervals.
"""

from lama.verify.trial import Goal, GoalVerdict, Outcome, Trial, TrialResult, run_trial

__all__ = ["Goal", "GoalVerdict", "Outcome", "Trial", "TrialResult", "run_trial"]
