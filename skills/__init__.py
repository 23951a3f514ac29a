"""Detection skills: executors that move an eye-in-hand RGB-D camera and find trusses.

:mod:`skills.base` holds the contract (the :class:`~skills.base.CameraRig` and
:class:`~skills.base.Perception` protocols, the :class:`~skills.base.Skill` lifecycle),
:mod:`skills.types` the values exchanged through it, :mod:`skills.errors` the error;
:mod:`skills.scan` is Skill A, :mod:`skills.look_around` Skill B; :mod:`skills.perception`,
:mod:`skills.tracking` and :mod:`skills.clustering` turn images into truss detections. Nothing
here imports pybullet, the simulator or the reasoner.
"""
