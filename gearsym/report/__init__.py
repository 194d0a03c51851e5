"""Reproduction of the paper: figures and REPORT.md (``gearsym reproduce``)."""

from .claims import CLAIMS as CLAIMS
from .claims import VERDICTS as VERDICTS
from .claims import Claim as Claim
from .reproduce import FULL as FULL
from .reproduce import QUICK as QUICK
from .reproduce import reproduce as reproduce
