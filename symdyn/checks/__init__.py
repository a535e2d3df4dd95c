"""Checks: derivations against each other, the numeric RNEA and the identities of
dynamics; generated code against the model; quadrotor hover and linearisation.  ``verify``
runs all of a model's checks by its kind."""
from .. import registry
from .backends import backend_checks
from .common import (DEFAULT_TOLERANCE, Check, random_parameter_values, random_states,
                     relative_error)
from .derivatives import central_differences, derivative_checks
from .derivations import agreement_checks, property_checks, rnea_checks, verify_robot
from .quadrotor import quadrotor_checks
from .suite import verify, verify_manipulator, verify_quadrotor, verify_tree

registry.register("manipulator", verify=verify_manipulator)
registry.register("quadrotor", verify=verify_quadrotor)
registry.register("tree", verify=verify_tree)

__all__ = ["Check", "DEFAULT_TOLERANCE", "agreement_checks", "backend_checks",
           "central_differences", "derivative_checks",
           "property_checks", "quadrotor_checks", "random_parameter_values", "random_states",
           "relative_error", "rnea_checks", "verify", "verify_manipulator",
           "verify_quadrotor", "verify_robot", "verify_tree"]
