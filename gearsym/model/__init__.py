"""The model as data: :class:`Model` (structure + values), the gear form, model files.

``paper_model()`` is the paper's eq. (7)-(8); ``gear_model(...)`` the 1-DOF gear form with
harmonics, asymmetric backlash and contact damping; ``load_model`` reads a model file (its
``[model]`` and ``[gear]`` tables) or a ``[model]`` table; ``as_model`` turns a :class:`~gearsym.params.GearParams` (the paper-parameter
shorthand) or a Model into a Model.
"""

from .clearance import SymbolicModel as SymbolicModel
from .clearance import symbolic_model as symbolic_model
from .gear import gear_model as gear_model
from .gear import gear_structure as gear_structure
from .gear import paper_model as paper_model
from .gear import rectangular_wave as rectangular_wave
from .spec import Element as Element
from .spec import Forcing as Forcing
from .spec import Harmonic as Harmonic
from .spec import Model as Model
from .spec import Structure as Structure
from .convert import as_model as as_model
from .files import load_model as load_model
