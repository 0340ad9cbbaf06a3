"""Motion files of other tools: MuJoCo-order qpos arrays and retargeted CSVs, read into taskrec
motions (and written back) through one entry point, :func:`~taskrec.importers.load.import_motion`.

Modules: :mod:`~taskrec.importers.files` (the bytes of each format),
:mod:`~taskrec.importers.qpos` (qpos rows to and from Pinocchio's layout),
:mod:`~taskrec.importers.checks` (an upright robot with its feet on the ground, joint limits),
:mod:`~taskrec.importers.load` (the formats, detection, the checks applied, writing).
"""
