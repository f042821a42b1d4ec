"""alohamora_lib: IMU attitude estimation against Vicon, for the Alohamora lessons.

Conventions: rotations map body to world, world z is up, Euler angles are ZYX
returned as ``[roll, pitch, yaw]``, quaternions are scalar-last ``[x, y, z, w]``,
units are s, rad/s and m/s².
"""
from .align import Prepared, prepare
from .data import Dataset, find_datasets, load_dataset, resolve_root
from .errors import AlohamoraDataError, DataRepairWarning
from .filters import (DEFAULT_ALPHA, accel_tilt, complementary, complementary_euler, integrate_gyro,
                      integrate_gyro_euler, madgwick, mahony)

__version__ = "0.1.0"

__all__ = ["AlohamoraDataError", "DataRepairWarning", "Dataset", "Prepared", "DEFAULT_ALPHA",
           "accel_tilt", "complementary", "complementary_euler", "find_datasets", "integrate_gyro",
           "integrate_gyro_euler", "load_dataset", "madgwick", "mahony", "prepare", "resolve_root"]
