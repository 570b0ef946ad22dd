"""ridelab.studies — one module per seed paper, the computations and reports behind
``ridelab reproduce`` (an edge layer: it may import every analysis and the figures; only the
command line imports it).

- :mod:`ridelab.studies.report`: the shared report builder (tables beside the paper's values,
  figures, claims, second-method checks, ``summary.json``, ``report.html``);
- :mod:`ridelab.studies.seed000`, ``seed001``, ``seed002``, ``seed003``, ``seed004``: one study each
  (``run_seed00N(quick=...)`` computes it, ``write_seed00N(study, outdir)`` writes it);
- :mod:`ridelab.studies.index`: the list of studies ``ridelab reproduce all`` runs and its
  index page.

Nothing is imported here, so that ``import ridelab.studies.report`` stays light.
"""
