"""Real robots over ROS 2: the LoCoBot topic map and (imported lazily) the DDS backend.

Nothing in this package's import path imports a DDS library; modules that talk DDS import it
inside their functions (the ``[hardware]`` extra).
"""
