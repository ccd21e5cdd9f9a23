"""Walking: footstep plans, a balance-consistent COM pattern (DCM on the linear inverted
pendulum), swing trajectories, and a driver that gives the whole-body controller its
feet and COM targets tick by tick."""

from .dcm import ComSample, DcmPattern
from .feet import Feet, SoleRectangle, feet_of
from .footsteps import Footstep, FootstepPlan, WalkPlanError, explicit_steps, repeated_steps
from .limits import StepLimits, check_plan
from .pattern import PaceLimits, WalkPattern, WalkSample, support_polygon
from .schedule import ContactInterval, ContactSchedule, Landing
from .timing import Phase, Timing, phases_of

__all__ = ["ComSample", "DcmPattern", "Feet", "SoleRectangle", "feet_of", "Footstep", "FootstepPlan",
           "WalkPlanError", "explicit_steps", "repeated_steps", "StepLimits", "check_plan", "PaceLimits",
           "WalkPattern", "WalkSample", "support_polygon", "ContactInterval", "ContactSchedule", "Landing", "Phase",
           "Timing", "phases_of"]
