"""Pick and place's grasping (thesis chapter IV): grasp sets, pruning, the choice.

- :mod:`lama.grasp.gsets` -- LGSET and PGSET[1..3] in their local frames (IV.3),
  the Little Robot's LGSET[2], LGSET[3] and its tailoring (IV.5);
- :mod:`lama.grasp.prune` -- pruning against the part, the cell, the reach and
  the holes (IV.4, VII.2), with the evidence of every range ruled out;
- :mod:`lama.grasp.operation` -- legal ranges over an operation's positions and
  straight motions, intersected (IV.1.3, IV.2);
- :mod:`lama.grasp.choose` -- the choice (IV.6);
- :mod:`lama.grasp.baseline` -- generate and test, the method the thesis argues
  against (IV.1.1), and the independent check of the pruning;
- :mod:`lama.grasp.report` -- what ``lama grasp`` shows.
"""

from lama.grasp.choose import Candidate, GraspChoice, NoLegalGrasp, centre_of_mass, choose, plan_grasp
from lama.grasp.gsets import GraspKind, GraspSet, Tailoring, grasp_sets, primitive_grasp_sets, side_lgsets, tailor
from lama.grasp.operation import GraspSetResult, Operation, OperationGrasps, Reaction, legal_grasps
from lama.grasp.prune import GraspOptions, GraspScene, Pruned, Ruling, prune
from lama.grasp.report import grasp_report

__all__ = [
    "Candidate",
    "GraspChoice",
    "GraspKind",
    "GraspOptions",
    "GraspScene",
    "GraspSet",
    "GraspSetResult",
    "NoLegalGrasp",
    "Operation",
    "OperationGrasps",
    "Pruned",
    "Reaction",
    "Ruling",
    "Tailoring",
    "centre_of_mass",
    "choose",
    "grasp_report",
    "grasp_sets",
    "legal_grasps",
    "plan_grasp",
    "primitive_grasp_sets",
    "prune",
    "side_lgsets",
    "tailor",
]
