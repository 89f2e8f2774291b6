"""``python -m drl_nav``: see :mod:`drl_nav.cli`."""
from .cli import main

main()
