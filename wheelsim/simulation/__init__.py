"""Inputs (wheel speeds, twists, schedules) -> per-step plan -> integration -> Trajectory (numpy)."""
