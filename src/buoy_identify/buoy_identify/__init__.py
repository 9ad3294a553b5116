"""Identification of the dynamics model from a trial's bag (no rclpy)."""
