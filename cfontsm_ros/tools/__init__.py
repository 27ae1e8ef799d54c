"""The ``cfontsm`` command line (:mod:`.cli`), the demo, and the helpers that start the nodes as
processes and watch them from outside (for the demo, the benchmarks and the tests). May import
everything else; imports rclpy only where it runs nodes.
"""
