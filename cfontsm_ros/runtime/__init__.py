"""The running loops' logic without ROS: modes, joint matching and input checks
(:mod:`.checks`), loop statistics (:mod:`.stats`) and the controller's loop (:mod:`.controller_loop`),
which the ``controller`` node wraps as ``bridge`` wraps :class:`~..hardware.bridge.Bridge`.
May import :mod:`..control`.
"""
