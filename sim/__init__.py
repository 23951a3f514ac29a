"""Simulation of the paper's mock-up, and the jobs that run on it.

This is the only package that imports pybullet. The simulated world: :mod:`sim.scenario`
(scenario TOML files, parsed by :mod:`sim.scenario_parser` into :mod:`sim.scenario_spec`) and
:mod:`sim.episode` (a sampled episode, its ground truth); :mod:`sim.rig` (the
:class:`skills.base.CameraRig` implementation) built from :mod:`sim.robot`,
:mod:`sim.kinematics`, :mod:`sim.camera` and :mod:`sim.scene`. The jobs: :mod:`sim.run` (one
episode, ``hypograph run``, or one skill, ``hypograph sim``), :mod:`sim.report` (its report),
:mod:`sim.ground_truth` (the ground-truth graph), :mod:`sim.scoring` (the paper's precision,
recall and outcome), :mod:`sim.experiment` (Table I and Fig. 9, ``hypograph experiment``) and
:mod:`sim.calibration` (Skill A against the paper's Table I, in :mod:`sim.paper`).
"""
