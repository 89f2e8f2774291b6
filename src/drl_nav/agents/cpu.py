"""CPU settings of a training run: the number of torch threads, and denormal floats flushed to zero.

Denormals (|x| < 1.2e-38) appear once networks have trained for a while: tiny gradients through saturated gates
and ReLUs, and Adam's moments of parameters that barely move.  x86 CPUs compute with them some 100 times slower
than with normal floats, which made the updates of trained networks 25-40 % slower than those of fresh ones
(``python -m drl_nav bench train`` measures fresh ones).  Flushing them to zero changes results only below
that magnitude.
"""
from __future__ import annotations

import os
from contextlib import contextmanager
from typing import Iterator

import torch


@contextmanager
def cpu_settings(threads: int, flush_denormal: bool) -> Iterator[None]:
    """Run the body with ``threads`` torch threads and, if ``flush_denormal``, denormals flushed to zero
    (where the CPU supports it); both are restored afterwards."""
    previous_threads = torch.get_num_threads()
    torch.set_num_threads(threads)
    flushed = bool(flush_denormal) and torch.set_flush_denormal(True)
    try:
        yield
    finally:
        if flushed:
            torch.set_flush_denormal(False)
        torch.set_num_threads(previous_threads)


def available_cores() -> int:
    """CPU cores this process may run on (its affinity where the OS has one, else all of the machine's)."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1
