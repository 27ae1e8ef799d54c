"""ROS 2 nodes: thin shells over the core that translate messages and parameters."""
