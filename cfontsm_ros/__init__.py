"""TDE + CFONTSM control of a cable-driven 2-DoF arm, as a ROS 2 Jazzy package with a ROS-free core.

Subpackages, each importing only those listed before it (and the standard scientific stack):

- :mod:`.control`: the control laws, fractional operators, TDE, gains, reference trajectories.
- :mod:`.plant`: the arm's models (rigid links, cables, actuator, encoders, disturbance).
- :mod:`.can`: CAN frame codecs and protocol tables (MIT mode, CiA 402, bus load); no bus I/O.
- :mod:`.runtime`: the running loops without ROS: modes, input checks, loop statistics, the
  controller loop.
- :mod:`.hardware`: the drives over python-can (one class per protocol) and the bridge's safety logic.
- :mod:`.emulation`: emulated drives of each protocol, backed by the plant; a loopback rig.
- :mod:`.offline`: scenarios, the offline simulator, metrics, comparison, tuning, plots.
- :mod:`.records`: run records as rosbag2 bags, and their analysis.
- :mod:`.nodes`: the ROS 2 nodes, thin shells over the above (messages and parameters only).
- :mod:`.tools`: the ``cfontsm`` command line, the demo, and process helpers.

:mod:`.config` finds the package's YAML files.
"""
