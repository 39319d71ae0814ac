"""Scenario families shipped with the package (YAML files, see auv_capture_env.scenarios.families)."""
