"""Layer 3, the results document: one model that writes, reads and validates ``results.json``
and emits its JSON Schema. Pure Python (pydantic): the scorer and the leaderboard read results
through it without MuJoCo or torch.
"""
