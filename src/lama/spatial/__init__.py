"""The spatial model: the shared service under every planner (thesis VII.1).

Box sets and intervals (``boxes``), FINDSPACE (``findspace``), INTERSECTION
(``intersection``), swept and interaction volumes (``swept``, ``interaction``)
and the world model (``world``).  This layer stands on ``lama.geometry`` and
never imports the reader, the planners or the CLI.
"""
