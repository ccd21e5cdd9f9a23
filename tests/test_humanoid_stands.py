"""The humanoid stands under PyBullet position control, and falls without it (docs/design.md §7).

Plain PyBullet and the robot registry only: these settings are the reference the physics
module reuses. A balance check that cannot fail proves nothing, hence the motors-off test.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet as pb
import pybullet_data
import pytest

from actionframes import robots

GRAVITY = -9.81  # [m/s²]
SOLVER_ITERATIONS = 50  # 5–10 make it tilt and creep
FRICTION = 1.0  # lateral friction of floor and feet
POSITION_GAIN = 0.2  # 1.0 makes the contacts chatter
VELOCITY_GAIN = 1.0
DURATION = 5.0  # [s]
FEET = ("l_foot", "r_foot")


@dataclass(frozen=True)
class Outcome:
    """How the upper body moved during a run, and which feet touch the floor at the end."""

    height_change: float  # base link frame z, end minus start [m]
    tilt: float  # angle between the base's z axis and the vertical at the end [rad]
    feet_on_floor: tuple[bool, bool]  # (left, right)


def simulate(time_step: float, motors: bool) -> Outcome:
    """Stand the humanoid at home on a plane and step for DURATION seconds.

    Args:
        time_step: [s].
        motors: True: position control to the home pose with forces = the URDF effort
            limits; False: every joint limp.
    """
    robot = robots.get("humanoid")
    client = pb.connect(pb.DIRECT)
    try:
        pb.setGravity(0.0, 0.0, GRAVITY, physicsClientId=client)
        pb.setTimeStep(time_step, physicsClientId=client)
        pb.setPhysicsEngineParameter(numSolverIterations=SOLVER_ITERATIONS, physicsClientId=client)
        plane = pb.loadURDF(f"{pybullet_data.getDataPath()}/plane.urdf", physicsClientId=client)
        pb.changeDynamics(plane, -1, lateralFriction=FRICTION, physicsClientId=client)
        body = pb.loadURDF(
            str(robot.urdf),
            robot.base_pose.xyz,  # loadURDF places the root link frame, not its COM
            pb.getQuaternionFromEuler(robot.base_pose.rpy),
            flags=pb.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=client,
        )
        infos = [pb.getJointInfo(body, j, physicsClientId=client)
                 for j in range(pb.getNumJoints(body, physicsClientId=client))]  # fmt: skip
        links = {info[12].decode(): info[0] for info in infos}
        revolute = [info for info in infos if info[2] == pb.JOINT_REVOLUTE]
        joints = [info[0] for info in revolute]
        home = [robot.home[info[1].decode()] for info in revolute]
        efforts = [info[10] for info in revolute]
        for joint, q in zip(joints, home):
            pb.resetJointState(body, joint, q, physicsClientId=client)
        for foot in FEET:
            pb.changeDynamics(body, links[foot], lateralFriction=FRICTION, physicsClientId=client)
        # PyBullet's default velocity motors would hold an uncommanded robot up.
        pb.setJointMotorControlArray(
            body, joints, pb.VELOCITY_CONTROL, forces=[0.0] * len(joints), physicsClientId=client
        )
        if motors:
            pb.setJointMotorControlArray(
                body,
                joints,
                pb.POSITION_CONTROL,
                targetPositions=home,
                positionGains=[POSITION_GAIN] * len(joints),
                velocityGains=[VELOCITY_GAIN] * len(joints),
                forces=efforts,
                physicsClientId=client,
            )

        def base_height_and_tilt() -> tuple[float, float]:
            com_position, orientation = pb.getBasePositionAndOrientation(body, physicsClientId=client)
            inertial_offset = pb.getDynamicsInfo(body, -1, physicsClientId=client)[3]
            rotation = np.array(pb.getMatrixFromQuaternion(orientation)).reshape(3, 3)
            height = com_position[2] - (rotation @ inertial_offset)[2]  # link frame origin
            return height, math.acos(np.clip(rotation[2, 2], -1.0, 1.0))

        start_height, _ = base_height_and_tilt()
        for _ in range(round(DURATION / time_step)):
            pb.stepSimulation(physicsClientId=client)
        height, tilt = base_height_and_tilt()
        on_floor = tuple(
            bool(pb.getContactPoints(body, plane, links[foot], -1, physicsClientId=client)) for foot in FEET
        )
        return Outcome(height - start_height, tilt, on_floor)
    finally:
        pb.disconnect(client)


@pytest.mark.parametrize("time_step", [1 / 240, 1 / 1000], ids=["240Hz", "1000Hz"])
def test_stands_under_position_control(time_step):
    outcome = simulate(time_step, motors=True)
    assert abs(outcome.height_change) < 0.05, outcome
    assert outcome.tilt < math.radians(5.0), outcome
    assert outcome.feet_on_floor == (True, True), outcome


def test_falls_with_motors_off():
    outcome = simulate(1 / 240, motors=False)
    assert outcome.height_change < -0.3 or outcome.tilt > math.radians(45.0), outcome
