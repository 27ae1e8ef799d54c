"""Run records: rosbag2 bags (MCAP) written crash-safe, read back, and the analysis of a run's
topics (tracking error, rates, plots). No ROS (``rosbags`` reads and writes the bags). May import
:mod:`..offline`.
"""
