"""Layer 1, the tasks: MuJoCo physics (``physics/``), task kinds (``tasks/``), the cost vector
(``costs``), the reward modes (``rewards``) and the Gymnasium env (``env``).

Importing this package is light; MuJoCo loads with ``physics.sim`` (when an env is built).
"""
