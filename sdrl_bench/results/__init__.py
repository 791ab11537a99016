"""Layer 3, the results document: one model that writes, reads and validates ``results.json``
and emits its JSON Schema. Pure Python (pydantic): the scorer and the leaderboard read results
through it without MuJoCo or torch.
"""


def episodes_frame(paths, pattern="results.json"):  # type: ignore[no-untyped-def]
    """One row per final-evaluation episode (see ``results.frames``)."""
    from .frames import episodes_frame as frame

    return frame(paths, pattern)


def curves_frame(paths, pattern="results.json"):  # type: ignore[no-untyped-def]
    """One row per periodic evaluation of each run (see ``results.frames``)."""
    from .frames import curves_frame as frame

    return frame(paths, pattern)


__all__ = ["curves_frame", "episodes_frame"]
