"""Playing test episodes: which episodes (:mod:`.protocol`), what drives them (:mod:`.policies`), one episode
in-process (:mod:`.runner`), many on several cores (:mod:`.parallel`), what each one gave (:mod:`.records`), and
the recorded episodes that evaluation must replay bit for bit (:mod:`.reference_episodes`).

The modules are imported one by one (this package re-exports nothing, so importing one loads no other).
"""
