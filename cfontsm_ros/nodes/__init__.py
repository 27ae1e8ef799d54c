"""ROS 2 nodes: thin shells over the core that translate messages and parameters into its calls.
The only subpackage that imports rclpy at module level.
"""
