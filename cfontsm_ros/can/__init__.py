"""CAN protocols of the drives (no ROS, no bus I/O): frame layouts and conversions."""
