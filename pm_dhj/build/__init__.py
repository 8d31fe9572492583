"""Build: a Pinocchio model, its loops and a task -> a loaded closed-loop mechanism.

Model surgery (locked joints, scaling), the home assembly and its policy, and the mobility
checks; :func:`from_pinocchio` is the door every reader goes through.
"""

__all__: list[str] = []
