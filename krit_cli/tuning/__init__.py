"""Tuning a model with krit's own numerics (no I/O): the functions used to shape the built-in
fighter's data until the paper's facts hold (continuation in a model coefficient, fold curves,
trims, hysteresis tracking by simulation). A layer above ``models`` and ``numerics``, beside the
runners: it may import both; nothing below imports it."""
