"""How the estimator's navigation state travels in nav_msgs/Odometry, read back (ROS-free: any object
with the message's fields, an rclpy message or a rosbags one).

The node (estimator_node.node) writes the pose in ``map`` with the covariance of (x, y, z, roll, pitch,
yaw) and the twist in ``base_link`` (REP-105); :func:`state_from_odometry` undoes both for the cloud and
for the evaluation of a bag.
"""
from __future__ import annotations

import numpy as np

from uav_model.vehicle import rotation_matrix

POSE_STATES = [0, 1, 2, 6, 7, 8]  # the navigation states the pose covariance holds, in its order


def euler_from_quaternion(q) -> np.ndarray:
    """ZYX roll, pitch, yaw of a quaternion (x, y, z, w fields)."""
    x, y, z, w = q.x, q.y, q.z, q.w
    return np.array([np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
                     np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0)),
                     np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))])


def state_from_odometry(msg) -> tuple[np.ndarray, np.ndarray]:
    """The 9 navigation states (velocity back in ``map``) and their covariance (no pose-twist cross terms)."""
    euler = euler_from_quaternion(msg.pose.pose.orientation)
    rot = rotation_matrix(euler[None])[0]
    p, v = msg.pose.pose.position, msg.twist.twist.linear
    x = np.concatenate([[p.x, p.y, p.z], rot @ np.array([v.x, v.y, v.z]), euler])
    cov = np.zeros((9, 9))
    cov[np.ix_(POSE_STATES, POSE_STATES)] = np.reshape(msg.pose.covariance, (6, 6))
    cov[3:6, 3:6] = rot @ np.reshape(msg.twist.covariance, (6, 6))[:3, :3] @ rot.T
    return x, cov
