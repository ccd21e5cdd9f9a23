"""The robot model: URDF/SRDF, geometry and meshes, the kinematic tree, placement, kinematics."""
