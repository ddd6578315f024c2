"""What every test shares: one Hypothesis profile.

Every property test runs derandomised (the examples are drawn from a hash of
the test, so a run is the same on every machine and every time: a failure is
reproducible and CI does not flake), without a per-example deadline (geometry
examples vary widely in cost and a slow machine is not a failure), without the
example database (a derandomised run has nothing to replay), and without the
too-slow health check (some strategies build whole solids).  A test sets only
its own ``max_examples``.
"""

from hypothesis import HealthCheck, settings

settings.register_profile(
    "lama",
    derandomize=True,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile("lama")
