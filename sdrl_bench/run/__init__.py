"""Layer 4, running: the training runner, run folders and checkpoints, the learning curve, the
episode loop for evaluation, provenance, calibration diagnostics."""
