"""pgswarm: planner-guided robot swarms on a MuJoCo digital twin of a LoCoBot PX100 swarm.

Layers, top to bottom (see the README): planning (PDDL -> GraphPlan -> ParallelPlan),
executive (the decentralized agent loop with success tokens), behaviours over skills,
perception, and the robot interface with its backends (twin, hardware, replay).
"""

from pgswarm.errors import ConfigError, InputError, PgswarmError

__version__ = "0.1.0"

__all__ = ["ConfigError", "InputError", "PgswarmError", "__version__"]
