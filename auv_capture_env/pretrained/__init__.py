"""Shipped pretrained weight files (``NAME.npz``), registered as the policies ``pretrained:NAME``.

See :mod:`auv_capture_env.policies.pretrained` for the format and
``baselines/recipes/`` for the recipes that produced them.
"""
