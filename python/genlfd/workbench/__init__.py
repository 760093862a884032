"""``genlfd workbench``: a local web application to record demonstrations, train, inspect and test
without programming (docs/workbench.md).

Modules: :mod:`~genlfd.workbench.session` (the state over one folder), :mod:`~genlfd.workbench.workcell`
(the simulated workcell: clicks to world points, the arm at a point, a filmed test),
:mod:`~genlfd.workbench.photos` (uploaded photos and their camera), :mod:`~genlfd.workbench.app`
(the routes), :mod:`~genlfd.workbench.security` (token, file names, uploads),
:mod:`~genlfd.workbench.paths` (clicks to paths), :mod:`~genlfd.workbench.overlays` (pictures),
:mod:`~genlfd.workbench.results` and :mod:`~genlfd.workbench.explain` (what training and a test
show, in pictures and words), :mod:`~genlfd.workbench.jobs` (background work),
:mod:`~genlfd.workbench.server` (serving); the page is under ``static/``.
"""
