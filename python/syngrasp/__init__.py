"""syngrasp: grasp analysis for fully actuated, underactuated and compliant hands.

The Rust engine of the `syngrasp` command-line tool, called from Python:

- ``analyze(scene, keys=None) -> dict``: the analysis report (the keys of
  ``syngrasp analyze``; ``keys`` keeps only those, computing only what they show);
- ``plan(scene, pregrasps=10, quality="gii", seed=1, offset=None, step=0.1) -> dict``;
- ``close(scene, step=0.1, synergy=False) -> dict``: the scene closed on its object;
- ``batch(items, keys=None, jobs=0, window=0)``: yields one record per item, in order,
  on every core (the records of ``syngrasp batch``).

A scene is a dict in the scene format (numpy arrays allowed) or its JSON text. In the
results every matrix is a float64 numpy array of shape (rows, cols). Bad input raises
``SceneError`` (a ``ValueError``) whose message names the field (``contacts[3].link``).
The work runs with the GIL released, so threads run analyses in parallel.
"""

from ._native import SceneError, analyze, batch, close, plan

__all__ = ["SceneError", "analyze", "batch", "close", "plan"]
