"""The one conversion of a transform (parent, child, translation, rotation) to a ROS message."""
from geometry_msgs.msg import TransformStamped


def transform_message(transform, stamp) -> TransformStamped:
    """
    Return the geometry_msgs/TransformStamped of ``transform`` stamped ``stamp``.

    ``transform``: anything with ``parent``, ``child``, ``translation`` (m) and ``rotation``
    (quaternion x, y, z, w), as ``buoy_sim.frames.Transform``.
    """
    message = TransformStamped()
    message.header.stamp = stamp
    message.header.frame_id, message.child_frame_id = transform.parent, transform.child
    t, r = message.transform.translation, message.transform.rotation
    t.x, t.y, t.z = transform.translation
    r.x, r.y, r.z, r.w = transform.rotation
    return message
