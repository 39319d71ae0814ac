"""Shipped scenario files (YAML); installed as the package ``auv_capture_env.configs``."""
