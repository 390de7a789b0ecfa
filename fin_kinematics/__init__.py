"""fin-kinematics: kinematics of the hybrid 3R-DoF bio-inspired robotic fin (Pinocchio)."""

from .closure import ClosureSolution, LoopClosure
from .errors import ClosureError, DescriptionError, FinError, FinValueError, LimitError
from .fin import Fin, load
from .inverse import ServoAngles, servo_angles
from .limits import Limit, LimitCheck, Limits
from .paths import MESH_DIR, URDF_PATH, XACRO_PATH
from .state import FinState

__version__ = "0.1.0"

__all__ = [
    "ClosureError", "ClosureSolution", "DescriptionError", "Fin", "FinError", "FinState",
    "FinValueError", "Limit", "LimitCheck", "LimitError", "Limits", "LoopClosure", "MESH_DIR",
    "ServoAngles", "URDF_PATH", "XACRO_PATH", "load", "servo_angles",
]
