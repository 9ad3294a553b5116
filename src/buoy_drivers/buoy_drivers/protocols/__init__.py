"""
Byte-level codecs of the buoy's serial devices (no ROS, no I/O).

Each module turns a byte stream into dataclasses and dataclasses back into bytes,
with framing, checksums and resynchronisation after garbage:

- ``keller``: Keller Series 30 pressure transmitter bus protocol (depth).
- ``vn100``: VectorNav VN-100 ASCII protocol (IMU).
- ``hull``: the buoy's hull-status board line protocol (bespoke).
- ``dynamixel``: ROBOTIS Dynamixel Protocol 2.0, X-series control table (wing servo).
- ``ballast``: the buoy's ballast-pump controller line protocol (bespoke).
"""
