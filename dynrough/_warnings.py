"""Warning categories, so that a caller can filter one condition without matching text.
All are DynroughWarning (a UserWarning)."""
from ._core import DynroughWarning


class CriticalSpeedWarning(DynroughWarning):
    """The speed is at or above the infinite beam's critical speed: near it the response is
    governed by the damping alone."""


class LiftOffWarning(DynroughWarning):
    """The total wheel load becomes negative: the wheel lifts off and the linear contact model
    does not hold there."""


class TransientWarning(DynroughWarning):
    """A record, or the approach to a span, is shorter than the car's start-up transient: the
    statistics include part of it."""
