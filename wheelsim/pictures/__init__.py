"""Pictures of robots and runs: footprint geometry (draw), PNG (plot), GIF (animate).

matplotlib is imported only inside the functions that draw, so importing this package is cheap.
"""
