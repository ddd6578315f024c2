"""Plans and strategies as values (thesis figs. 1.8, 1.10, 5.3; LANGUAGE.md 6, 7).

The reader (:mod:`lama.read`) fills these values from ``.lama`` text; the
Feedback Planner (:mod:`lama.feedback`) consumes them.  This layer sits below
the reader and above the pick-and-place planner (docs/design.md principle 2).
"""
