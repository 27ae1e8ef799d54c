"""The drives on a python-can bus and the bridge's safety logic between commands and drives.

:class:`~.drives.Drives` is the interface every protocol implements (MIT mode:
:mod:`.mit_drives`, CiA 402 CST: :mod:`.cia402_drives`), found by name in
:data:`~.drives.PROTOCOLS`; :class:`~.bridge.Bridge` checks commands, feedback and limits each
cycle and latches faults; :mod:`.transmission` converts motor side to joint side. No ROS.
May import :mod:`..can` and :mod:`..runtime`.
"""
