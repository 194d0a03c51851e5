"""Physical gear data: a ``[gear]`` table in SI units, made dimensionless by the SymPy reduction
of the torsional equations, and the model files that carry it.

:mod:`~gearsym.physical.units` parses the quantities (pint) and converts them with the
derivation's own formulas (:mod:`gearsym.symbolic.reduction`); :mod:`~gearsym.physical.scaling`
holds a model's physical scaling and the commands' physical inputs and outputs;
:mod:`~gearsym.physical.files` is :func:`~gearsym.physical.files.load_model`, the one way to read a
model file.  The layer sits on the derivation (it imports ``model`` and ``symbolic``) and below
everything that runs a model.
"""
