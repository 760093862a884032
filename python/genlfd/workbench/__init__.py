"""``genlfd workbench``: a local web application to record demonstrations, train, inspect and test
without programming (docs/workbench.md).

Modules: :mod:`~genlfd.workbench.session` (the state over one folder and the workcell),
:mod:`~genlfd.workbench.app` (the routes), :mod:`~genlfd.workbench.security` (token, file names,
uploads), :mod:`~genlfd.workbench.paths` (clicks to paths), :mod:`~genlfd.workbench.overlays`
(pictures), :mod:`~genlfd.workbench.explain` (training in words), :mod:`~genlfd.workbench.jobs`
(background work), :mod:`~genlfd.workbench.server` (serving); the page is under ``static/``.
"""
