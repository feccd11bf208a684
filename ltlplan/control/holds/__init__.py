"""What the actor-critic's simulation holds between samples besides the sampled policy, one part
per module: the model-based hold (:mod:`~ltlplan.control.holds.predicted`), the practical zone
(:mod:`~ltlplan.control.holds.zone`), the sliding hold (:mod:`~ltlplan.control.holds.sliding`)
and the face guard (:mod:`~ltlplan.control.holds.guard`).

Each part reads and writes its fields of the simulation's :class:`~ltlplan.control.state.Held`
and offers the loop its condition (``> 0``: an event) where it arms one.
"""

from .guard import FaceGuard
from .predicted import PredictedHold, Prediction
from .sliding import SlidingHold
from .zone import PracticalZone

__all__ = ["FaceGuard", "PracticalZone", "PredictedHold", "Prediction", "SlidingHold"]
