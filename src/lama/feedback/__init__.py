"""The Feedback Planner (thesis chapter V): qualitative simulation of motions
into contact histories (V.2), instantiation of strategies (V.3), parameters,
error tests and decisions, and code generation into LLAMA (V.3.2).

It sits above :mod:`lama.llama` and :mod:`lama.sim`, so that every program it
writes can be checked on a backend before anyone runs it (docs/design.md
principle 2).
"""
