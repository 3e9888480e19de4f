"""wheeljump: make a wheeled-bipedal robot jump to exactly the height asked."""

from wheeljump.robot import DEFAULT_ROBOT, RobotSpec

__all__ = ["DEFAULT_ROBOT", "RobotSpec"]
__version__ = "0.1.0"
