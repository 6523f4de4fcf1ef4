"""Robot -> wheel Jacobians M, S, W, their analysis, steering and mobility (pure numpy)."""
