"""Trajectories to files: CSV, and atomic writing of output files."""
