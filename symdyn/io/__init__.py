"""Robot formats: the whitelist expression parser, robot files (YAML) of each model kind,
and the bundled robots.  Imports ``symdyn.model`` only."""
from .. import registry
from .bundled import bundled_robot_names, bundled_robot_path
from .expressions import parse_expression, symbol, to_expression
from .load import load_document, load_robot, resolve_robot_source
from .manipulator_file import robot_from_document
from .quadrotor_file import quadrotor_from_document
from .tree_file import robot_or_tree_from_document, tree_from_document

registry.register("manipulator", read=robot_or_tree_from_document)
registry.register("quadrotor", read=quadrotor_from_document)
registry.register("tree", read=tree_from_document)

__all__ = ["bundled_robot_names", "bundled_robot_path", "load_document", "load_robot",
           "parse_expression", "quadrotor_from_document", "resolve_robot_source",
           "robot_from_document", "symbol", "to_expression", "tree_from_document"]
