"""Driving to a goal: paths, controllers (pose error -> twist) and the closed loop over the integrator."""
