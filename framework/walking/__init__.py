"""Walking: footstep plans, a balance-consistent COM pattern (DCM on the linear inverted
pendulum), swing trajectories, and a driver that gives the whole-body controller its
feet and COM targets tick by tick."""

from actionframes.walking.dcm import ComSample, DcmPattern
from actionframes.walking.feet import Feet, SoleRectangle, feet_of
from actionframes.walking.footsteps import Footstep, FootstepPlan, WalkPlanError, explicit_steps, repeated_steps
from actionframes.walking.limits import StepLimits, check_plan
from actionframes.walking.pattern import PaceLimits, WalkPattern, WalkSample, support_polygon
from actionframes.walking.schedule import ContactInterval, ContactSchedule, Landing
from actionframes.walking.timing import Phase, Timing, phases_of

__all__ = [
    "ComSample",
    "DcmPattern",
    "Feet",
    "SoleRectangle",
    "feet_of",
    "Footstep",
    "FootstepPlan",
    "WalkPlanError",
    "explicit_steps",
    "repeated_steps",
    "StepLimits",
    "check_plan",
    "PaceLimits",
    "WalkPattern",
    "WalkSample",
    "support_polygon",
    "ContactInterval",
    "ContactSchedule",
    "Landing",
    "Phase",
    "Timing",
    "phases_of",
]
