"""Evaluations beyond the paper's test protocol: the registry of named suites (:mod:`.registry`), the BARN
benchmark (:mod:`.barn`, its protocol :mod:`.barn_protocol` and worlds :mod:`.barn_worlds`), the generalization
suite (:mod:`.generalization`), and the sensor-noise sweep (:mod:`.noise_sweep`, run by ``evaluate
--noise-sweep``, not a registered suite).

The modules are imported one by one (this package re-exports nothing, so importing one loads no other).
"""
