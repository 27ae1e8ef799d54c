"""The offline tools: scenario files, the closed-loop simulator, metrics, the comparison of the
controllers, the gain tuner and plots. No ROS. May import :mod:`..control`, :mod:`..plant` and
:mod:`..config`.
"""
