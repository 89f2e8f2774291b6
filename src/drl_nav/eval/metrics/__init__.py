"""Measuring test episodes: the paper's figures, outcome rates, SPL and smoothness per agent and world
(:mod:`.aggregate`), and the footprint clearance along a trajectory (:mod:`.clearance`).

The modules are imported one by one (this package re-exports nothing, so importing one loads no other).
"""
