"""Simulation of the paper's mock-up: scenarios, the pybullet rig, scoring and calibration.

This is the only package that imports pybullet. Modules: :mod:`sim.scenario` (scenario TOML
files) and :mod:`sim.episode` (sampled ground truth); :mod:`sim.rig` (the
:class:`skills.base.CameraRig` implementation) built from :mod:`sim.robot`,
:mod:`sim.kinematics`, :mod:`sim.camera` and :mod:`sim.scene`; :mod:`sim.scoring` (the paper's
precision, recall and outcome); :mod:`sim.calibration` (Skill A against the paper's Table I).
"""
