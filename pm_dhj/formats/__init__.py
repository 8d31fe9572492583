"""Formats: every reader and writer of a mechanism file, in one package.

``urdf_loops`` (the ``pm:`` declarations of a closed-loop URDF), ``urdf_tree`` (the standard
part), ``gepetto`` (URDF + YAML), ``xacro_eval``, ``mjcf`` (read and write), ``sdf``,
``task_file`` (a foreign file's task keys), ``robots`` (example-robot-data) and ``loader`` (a
file -> engine, by its suffix).
"""

__all__: list[str] = []
