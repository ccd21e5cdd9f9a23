"""Everything a plugin author builds on, in one import.

A task, frame or criterion plugin subclasses one of the contracts and, for the kinematics,
uses the relative-kinematics algebra::

    from actionframes.plugin_api import RelativeKinematics, Task, par

The built-in plugins (``actionframes.plugins``) import from here too; docs/plugin_guide.md
says what each name is for. ``par`` is :mod:`actionframes.parameters`, the checks that give
a plugin's bad parameters the same messages as the built-ins'.
"""

from __future__ import annotations

from actionframes import parameters as par
from actionframes.collision.distance import BodyPairs, collision_bodies, pairs_between
from actionframes.collision.potential import CollisionPotential, CollisionValue
from actionframes.descriptors.criterion import Criterion, CriterionValue, JointQuadratic, MinDistanceRows
from actionframes.descriptors.evaluated_task import EvaluatedTask
from actionframes.descriptors.frame import DerivedFrame, Frame, FrameForm, FrameJacobians, Pose
from actionframes.descriptors.frame_resolver import resolve_frame
from actionframes.descriptors.relative import Attachment, Evaluation, RelativeKinematics, same_rotation
from actionframes.descriptors.task import Task
from actionframes.descriptors.task_form import TaskForm
from actionframes.errors import ConfigurationError, ParameterError, UnknownNameError
from actionframes.model.kinematics import Kinematics
from actionframes.model.robot import Robot

__all__ = [
    "Task",
    "EvaluatedTask",
    "TaskForm",
    "Frame",
    "DerivedFrame",
    "FrameForm",
    "FrameJacobians",
    "Pose",
    "resolve_frame",
    "Criterion",
    "CriterionValue",
    "JointQuadratic",
    "MinDistanceRows",
    "CollisionPotential",
    "CollisionValue",
    "BodyPairs",
    "collision_bodies",
    "pairs_between",
    "RelativeKinematics",
    "Evaluation",
    "Attachment",
    "same_rotation",
    "Kinematics",
    "Robot",
    "par",
    "ConfigurationError",
    "ParameterError",
    "UnknownNameError",
]
