"""The decentralized executive: the paper's agent loop, success tokens, epochs and mappings.

The executive knows plans, mappings and tokens; it knows no world and no MuJoCo. See
``pgswarm/executive/README.md`` for every choice made where the paper leaves one open.
"""

from pgswarm.comms.sensor import SensorReading
from pgswarm.executive.agent import DEFAULT_P_SWITCH_GROUPS, GROUP_ASSIGNMENTS, Agent
from pgswarm.executive.epochs import EpochRecord, child_epoch, is_newer, root_epoch, state_text
from pgswarm.executive.events import EVENT_KINDS, Event, EventLog, plan_text
from pgswarm.executive.expressions import (
    Compiled,
    EvalContext,
    Expr,
    ExpressionError,
    Vocabulary,
    compile_expr,
    parse_expr,
)
from pgswarm.executive.gossip import Gossip, Message
from pgswarm.executive.mappings import (
    FIELD,
    ActionMapping,
    GroundAction,
    GroundPredicate,
    Mappings,
    PredicateMapping,
    SwarmProgram,
    action_text,
)
from pgswarm.executive.tokens import Digest, Token, TokenSet

__all__ = [
    "DEFAULT_P_SWITCH_GROUPS",
    "EVENT_KINDS",
    "FIELD",
    "GROUP_ASSIGNMENTS",
    "ActionMapping",
    "Agent",
    "Compiled",
    "Digest",
    "EpochRecord",
    "EvalContext",
    "Event",
    "EventLog",
    "Expr",
    "ExpressionError",
    "Gossip",
    "GroundAction",
    "GroundPredicate",
    "Mappings",
    "Message",
    "PredicateMapping",
    "SensorReading",
    "SwarmProgram",
    "Token",
    "TokenSet",
    "Vocabulary",
    "action_text",
    "child_epoch",
    "compile_expr",
    "is_newer",
    "parse_expr",
    "plan_text",
    "root_epoch",
    "state_text",
]
