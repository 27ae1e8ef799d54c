"""The offline tools: scenario and family files, the closed-loop simulator and its lockstep
(batched) form, metrics, the comparison of the controllers with its paired statistics, the gain
tuner and plots. No ROS. May import :mod:`..control`, :mod:`..plant` and :mod:`..config`.
"""
