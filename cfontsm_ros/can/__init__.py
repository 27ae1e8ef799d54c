"""CAN protocols of the drives as data: frame layouts, value codecs, state machines, bus load.

No bus I/O and no ROS: plain functions and tables (``canopen``'s object dictionary types for
CiA 402's objects). Imports nothing else of the package.
"""
