"""Rendering, isolated from the core; matplotlib is imported only when a frame is drawn."""
