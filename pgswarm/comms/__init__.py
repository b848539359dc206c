"""Communication between agents: the simulated radio and external sensor reports."""

from pgswarm.comms.radio import Radio, RadioPort
from pgswarm.comms.sensor import SensorReading

__all__ = ["Radio", "RadioPort", "SensorReading"]
