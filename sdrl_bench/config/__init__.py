"""Layer 0, documents and files: strict YAML models (task spec, protocol, baseline), overrides,
the cost names, where the shipped data lives, atomic file writes.

Imports nothing else from the package; no MuJoCo, no torch.
"""
