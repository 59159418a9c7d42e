"""The papers of the book, one package each: ``roughnav/papers/<paper_id>/``.

Each holds ``config.py`` (the typed config, its profiles and the typed run parameters: the only
module :mod:`roughnav.registry` imports), ``train.py`` (run specs and trainers), ``evaluate.py``
(test episodes and the ``roughnav evaluate`` front), ``analysis.py`` (tables and the paper's
analyses) and ``figures.py`` (the paper's figures and its sweep figures). This ``__init__``
imports nothing, so a trainer's recorded sources are its own paper's modules only.
"""
