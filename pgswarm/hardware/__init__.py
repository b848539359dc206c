"""Real robots over ROS 2: the LoCoBot topic map, the fleet file and (imported lazily) DDS.

- :mod:`~pgswarm.hardware.topic_map`: topic names and types per robot namespace;
- :mod:`~pgswarm.hardware.fleet`: the validated fleet file (robots, network, key, safety);
- :mod:`~pgswarm.hardware.ros_types`: ROS 2 messages as Cyclone DDS types (ROS 2 type names);
- :mod:`~pgswarm.hardware.dds`: one DDS participant with ROS 2-named topics;
- :mod:`~pgswarm.hardware.ros_robot`: :class:`pgswarm.robot.Robot` over DDS, with the watchdog,
  the e-stop and stale-sensor errors;
- :mod:`~pgswarm.hardware.token_link`: the swarm's authenticated token topic;
- :mod:`~pgswarm.hardware.arena_map`: the fleet's measured tag map and arena for perception;
- :mod:`~pgswarm.hardware.dds_world`: the World contract over DDS (``pgswarm run --world
  hardware``: one process drives every robot of a fleet) and the robot stack an agent builds.

Nothing in this package's import path imports a DDS library; modules that talk DDS import it
inside their functions (the ``cyclonedds`` package, the ``[hardware]`` extra).
"""
