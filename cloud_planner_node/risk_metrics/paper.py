"""The paper's risk metric (5.3): the probability of coming within dsafe of a building per step (eq 17-20),
the battery's remaining useful life (eq 21-24), and their union f_mfail (eq 16)."""
from __future__ import annotations

from ..risk import assess
from . import register

register("paper")(assess)
