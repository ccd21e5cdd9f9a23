"""What the built-in task descriptors share (not a plugin): parameter helpers on top of
:class:`actionframes.descriptors.evaluated_task.EvaluatedTask`, and the momentum tasks' common part."""

from __future__ import annotations

from abc import abstractmethod
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from actionframes.descriptors import evaluated_task as descriptor
from actionframes.plugin_api import Evaluation, Frame, TaskForm, resolve_frame

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Kinematics, Robot


class EvaluatedTask(descriptor.EvaluatedTask):
    """:class:`actionframes.descriptors.evaluated_task.EvaluatedTask` with the built-ins' parameter helpers."""

    # -- shared parameter handling -----------------------------------------------------------
    def _frame(self, robot: Robot, spec: Any, param: str) -> Frame:
        return resolve_frame(robot, spec, parameter=param, owner=type(self).__name__)

    def _repr(self, **fields: Any) -> str:
        parts = []
        for key, value in fields.items():
            if value is None:
                continue
            if isinstance(value, np.ndarray):
                value = tuple(round(float(v), 6) for v in value)
            parts.append(f"{key}={value!r}")
        if self.target is not None:
            parts.append(f"target={tuple(round(float(v), 6) for v in self.target)}")
        if not np.all(self.weight == 1.0):
            w = self.weight
            parts.append(f"weight={float(w[0]) if np.all(w == w[0]) else tuple(float(v) for v in w)}")
        return f"{type(self).__name__}({', '.join(parts)})"


def frame_text(frame: Frame) -> str | Frame:
    """How a frame shows in a task's repr: 'world', a body name, or the frame itself."""
    name = type(frame).__name__
    if name == "WorldFrame":
        return "world"
    f: Any = frame  # the built-in body frame, recognised by name
    if name == "BodyFrame" and not (np.any(f.position) or np.any(f.rpy)):
        return str(f.body)
    return frame


class MomentumTask(EvaluatedTask):
    """Shared part of the velocity-level momentum tasks: bodies, components, frame.

    Subclasses call ``_setup`` in their constructor and implement ``_jacobian(kin)``, the
    world-axes momentum Jacobian (3, dof) of the bodies ``self._body_list`` (None: the
    whole robot).
    """

    velocity_level = True

    def _setup(self, robot: Robot, root: Any, components: Any, expressed_in: Any) -> None:
        from actionframes import parameters as par
        from actionframes.plugins.frames.com import mass_bodies

        owner = type(self).__name__
        bodies = mass_bodies(robot, root, "root", owner)  # checks that some body has mass
        # None: the whole robot, the Kinematics' cached fast path
        self._body_list = None if root is None else [int(b) for b in bodies]
        self._bodies = bodies  # those with mass (the others add nothing)
        self.root = None if root is None else robot.bodies[robot.body_index(root)].name
        self.expressed_in = self._frame(robot, expressed_in, "expressed_in")
        self._world = type(self.expressed_in).__name__ == "WorldFrame"
        self.components, rows = par.components(components, "components", owner)
        self._rows = np.array(rows, dtype=np.int64)
        self._rows.flags.writeable = False
        self.dim = len(rows)
        self.component_names = tuple(self.components)

    @abstractmethod
    def _jacobian(self, kin: Kinematics) -> NDArray[np.float64]:
        """The momentum Jacobian in world axes, (3, dof)."""

    #: the momentum's form kind (``"linear_momentum"``, ``"angular_momentum"``)
    form_kind: str

    def compiled_form(self) -> TaskForm | None:
        """The momentum over the task's bodies in world axes; None when expressed in
        another frame (its rotation is not part of the form)."""
        if not self._world:
            return None
        return TaskForm(self.form_kind, bodies=self._bodies, rows=self._rows)

    def evaluate(self, kin: Kinematics) -> Evaluation:
        """J = (A_F0 W)[rows] with W = :meth:`_jacobian`, x = J q̇."""
        W = self._jacobian(kin)
        if not self._world:
            W = self.expressed_in.pose(kin).R.T @ W
        J = W[self._rows]
        return Evaluation(J @ kin.qd, J)

    def __repr__(self) -> str:
        return self._repr(
            root=self.root,
            expressed_in=None if self._world else frame_text(self.expressed_in),
            components=self.components,
        )


__all__ = ["EvaluatedTask", "MomentumTask", "frame_text"]
