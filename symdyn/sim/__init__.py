"""Simulation with generated code: forward dynamics integrated with an energy-balance
watch, computed-torque control, and the quadrotor's LQR flight.  Imports the runtime's
loaded modules only through their functions (``fd``, ``M``, ``f`` ...)."""
from .batch import Trajectories
from .control import computed_torque, quintic_reference
from .quadrotor_flight import Flight, fly, lqr_gain, step_scenario
from .simulation import METHODS, SimulationError, Trajectory, energy, simulate
from .tree import momentum, simulate_tree

__all__ = ["Flight", "METHODS", "SimulationError", "Trajectories", "Trajectory", "computed_torque",
           "energy", "fly", "lqr_gain", "momentum", "quintic_reference", "simulate",
           "simulate_tree", "step_scenario"]
