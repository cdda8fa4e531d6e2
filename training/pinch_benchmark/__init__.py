"""The graded Pinch-v1 benchmark behind ``training/benchmark.py`` (its usage: ``cli``).

``policies`` loads and runs the compared policies, ``ceiling`` plans the privileged candidates
of the ceiling column and the ``hard`` ablation and picks the ceiling, ``runner`` runs fixed
episode lists on the native vector env, ``distributed`` shards them on Ray, ``stats`` computes
the intervals and metrics, ``report`` writes ``episodes.csv`` and ``benchmark.md``, ``media``
the plots and GIFs, and ``cli`` is the command line.
"""
