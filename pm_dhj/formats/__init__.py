"""Formats: every reader and writer of a mechanism file, in one package.

``files`` (model and task files read safely), ``urdf_loops`` (the ``pm:`` declarations of a
closed-loop URDF), ``urdf_tree`` (the standard part), ``gepetto`` (a Gepetto YAML's loops,
actuators and joint changes), ``xacro_eval``, ``mjcf_tree`` (the MJCF as Pinocchio is given it),
``mjcf_read``, ``mjcf_write``, ``sdf`` and ``sdf_file`` (its syntax), ``task_file`` (a foreign
file's task keys, merged into the one :class:`~pm_dhj.mechanism.task.Task`), ``loops`` (every
reader's loop constraints and their messages), ``robots`` (example-robot-data) and ``loader`` (a
file -> engine, by its suffix).
"""

__all__: list[str] = []
