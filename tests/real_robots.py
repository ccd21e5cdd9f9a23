"""Real third-party robot descriptions for the tests (the example-robot-data wheel).

The wheel installs its robots under ``<site-packages>/cmeel.prefix/share/example-robot-data``
(a ROS package, found by ``package://example-robot-data/...`` through AMENT_PREFIX_PATH or
the upward search from the URDF).
"""

from __future__ import annotations

import sysconfig
from pathlib import Path

PREFIX = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix"
PACKAGE = PREFIX / "share" / "example-robot-data"
ROBOTS = PACKAGE / "robots"

G1_URDF = ROBOTS / "g1_description" / "urdf" / "g1_29dof_rev_1_0.urdf"
TALOS_URDF = ROBOTS / "talos_data" / "robots" / "talos_full_v2.urdf"
TALOS_SRDF = ROBOTS / "talos_data" / "srdf" / "talos.srdf"
PANDA_URDF = ROBOTS / "panda_description" / "urdf" / "panda.urdf"
PANDA_SRDF = ROBOTS / "panda_description" / "srdf" / "panda.srdf"

if not G1_URDF.is_file():  # a missing test dependency must fail loudly, never skip
    raise ImportError(f"example-robot-data is not installed (no {G1_URDF}); pip install '.[test]'")
