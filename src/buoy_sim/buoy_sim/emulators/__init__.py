"""
Pure models of the buoy's serial devices, each answering its real protocol.

An emulator is driven explicitly: ``feed(data, now)`` returns the bytes the device
answers, ``poll(now)`` the bytes it streams by time ``now`` (seconds, any monotonic
origin). ``inject(fault, duration, value, now)`` injects the faults named in
buoy_msgs/srv/InjectFault. ``pty_bridge.PtyBridge`` puts an emulator on a pseudo-terminal.
"""
