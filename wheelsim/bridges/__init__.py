"""Bridges to the ecosystem: ros2_controllers parameters out, URDF in."""
