"""Quadrotors: the robot file, the Newton–Euler derivation and the 12-state model."""
from .derivation import STATE_NAMES, QuadrotorModel, derive_quadrotor
from .flight import Flight, fly, lqr_gain, step_scenario
from .model import Quadrotor, quadrotor_from_document

__all__ = ["Flight", "STATE_NAMES", "Quadrotor", "fly", "lqr_gain", "step_scenario", "QuadrotorModel", "derive_quadrotor",
           "quadrotor_from_document"]
