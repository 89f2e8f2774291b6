"""What an evaluation writes: metric files and ``report.md`` (:mod:`.report`), the figures (:mod:`.figures`,
drawn by :mod:`.charts` and :mod:`.trajectories` in the colours of :mod:`.colours`), rosbags of episodes
(:mod:`.bags`), and the paper's own results set beside ours (:mod:`.paper_results`).

The modules are imported one by one (this package re-exports nothing, so importing one loads no other).
"""
