"""The application: scene files and the ``ancf-casadi`` command line, the top of the package.

This layer owns the scene format (:mod:`~ancf_casadi.app.scene` with its tables: geometry and members in
:mod:`~ancf_casadi.app.scene_members`, ``[analysis]`` in :mod:`~ancf_casadi.app.analysis`, ``[model]`` in
:mod:`~ancf_casadi.app.auto`, the key checks and :class:`SceneError` in :mod:`~ancf_casadi.app.scene_tables`),
the command line (:mod:`~ancf_casadi.app.cli`, ``ancf-casadi study`` in :mod:`~ancf_casadi.app.study_command`)
and its output folders (:mod:`~ancf_casadi.app.outdir`).  Every other layer is below it; none imports it.
"""
