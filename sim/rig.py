"""The simulated test rig: arm, eye-in-hand camera and mock-up plant in one pybullet world.

:class:`Rig` implements :class:`skills.base.CameraRig`, so skills run on it exactly as they
would on a real arm. It is the only object that owns a pybullet connection. One rig serves many
episodes: :meth:`Rig.load` swaps the plant, puts the arm at rest and reseeds the sensor noise
(:mod:`sim.worker` keeps one per worker process of an experiment).

Example:
    >>> from sim.scenario import find_scenario, load_scenario
    >>> episode = load_scenario(find_scenario("1")).episode(0)
    >>> with Rig(episode) as rig:
    ...     rig.move_camera((0.55, 0.0, 0.6), (0.95, 0.0, 0.6)).reached
    True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import TracebackType

import numpy as np
import numpy.typing as npt

from sim.bullet import p
from sim.camera import CameraModel
from sim.culling import Culling, body_balls
from sim.episode import Episode
from sim.kinematics import axis_angle_matrix
from sim.robot import Arm, ArmConfig
from sim.scene import PlantBodies, build_plant, build_surroundings, remove_plant
from skills.errors import SkillError
from skills.types import MoveResult, RGBDImage, Vec3

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class RigConfig:
    """Everything about the rig that is not the plant.

    Attributes:
        camera: intrinsics and noise of the camera.
        arm: the arm, its pedestal, the camera mount and the reach tolerances.
        hand_eye_error: standard deviations (m, rad) of the fixed error between the camera pose
            the rig reports and the pose it renders from, drawn once per episode: an imperfect
            eye-in-hand calibration.
        gui: open pybullet's GUI instead of the headless DIRECT mode.
    """

    camera: CameraModel = field(default_factory=CameraModel)
    arm: ArmConfig = field(default_factory=ArmConfig)
    hand_eye_error: tuple[float, float] = (0.003, math.radians(0.3))
    gui: bool = False


class Rig:
    """A pybullet world with the arm, the camera and (after :meth:`load`) a plant.

    Args:
        episode: the plant to build; none yet if omitted.
        config: the rig's configuration.
        seed: seed of the sensor noise; the episode's seed if omitted.
    """

    def __init__(self, episode: Episode | None = None, config: RigConfig | None = None,
                 *, seed: int | None = None) -> None:
        self.config = config or RigConfig()
        self.client: int = p.connect(p.GUI if self.config.gui else p.DIRECT)
        if self.client < 0:
            raise SkillError("cannot connect to pybullet")
        if self.config.gui:
            p.configureDebugVisualizer(p.COV_ENABLE_GUI, 0, physicsClientId=self.client)
        self.arm = Arm(self.client, self.config.arm)
        self.surroundings, self.backdrop = build_surroundings(
            self.client, self.config.arm.pedestal_height, backdrop=not self.config.gui)
        # a GUI shows every body; headless, the renderer is spared what the camera cannot see
        self.culling = None if self.config.gui else Culling(
            self.client, body_balls(self.client, self.arm.body)
            + body_balls(self.client, self.surroundings[2]))
        self.episode: Episode | None = None
        self.plant: PlantBodies | None = None
        self._rng = np.random.default_rng(0 if seed is None else seed)
        self._calibration = np.eye(4)
        if episode is not None:
            self.load(episode, seed=seed)

    def load(self, episode: Episode, *, seed: int | None = None) -> None:
        """Replace the plant by ``episode``'s, put the arm at rest and reseed the noise (episode
        seed by default): the rig is then as a new one built for ``episode`` would be."""
        self._check_open()
        if self.plant is not None:
            if self.culling is not None:
                self.culling.remove(self.plant.all())
            remove_plant(self.client, self.plant)
            self.plant = None
        self.arm.rest()
        self.episode = episode
        self.plant = build_plant(self.client, episode)
        if self.culling is not None:
            self.culling.add([ball for body in self.plant.all()
                              for ball in body_balls(self.client, body)])
        self._rng = np.random.default_rng(episode.seed if seed is None else seed)
        self._calibration = _small_transform(self._rng, *self.config.hand_eye_error)

    def move_camera(self, position: Vec3, look_at: Vec3) -> MoveResult:
        """Move the camera by IK; see :meth:`sim.robot.Arm.move_camera`."""
        self._check_open()
        return self.arm.move_camera(position, look_at)

    def capture(self) -> RGBDImage:
        """Render an RGB-D image from the camera's actual pose.

        The reported pose carries the hand-eye calibration error; the image does not.
        """
        self._check_open()
        actual = self.arm.camera_pose()
        self._cull(actual)
        rgb, depth = self.config.camera.render(self.client, actual, self._rng, self.backdrop)
        return RGBDImage(rgb=rgb, depth=depth, intrinsics=self.config.camera.intrinsics(),
                         camera_pose=actual @ self._calibration)

    def fov(self) -> tuple[float, float]:
        """Horizontal and vertical field of view (rad)."""
        return self.config.camera.fov()

    def camera_pose(self) -> FloatArray:
        """The camera's actual pose (no calibration error)."""
        return self.arm.camera_pose()

    def segmentation(self) -> npt.NDArray[np.int32]:
        """Body id per pixel from the current camera pose (-1: background). Tests only."""
        self._check_open()
        actual = self.arm.camera_pose()
        self._cull(actual)
        return self.config.camera.segmentation(self.client, actual, self.backdrop)

    def visible_tomato_pixels(self) -> list[int]:
        """Per truss of the episode, how many pixels of its tomatoes the camera sees now."""
        if self.plant is None:
            return []
        ids = self.segmentation()
        return [int(np.isin(ids, bodies).sum()) for bodies in self.plant.trusses]

    def close(self) -> None:
        """Disconnect from pybullet; the rig cannot be used afterwards."""
        if self.client >= 0:
            p.disconnect(physicsClientId=self.client)
            self.client = -1

    def __enter__(self) -> Rig:
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 traceback: TracebackType | None) -> None:
        self.close()

    def _cull(self, pose: FloatArray) -> None:
        if self.culling is not None:
            camera = self.config.camera
            self.culling.apply(pose, camera.intrinsics().fx, (camera.width, camera.height),
                               camera.near, camera.far)

    def _check_open(self) -> None:
        if self.client < 0:
            raise SkillError("the simulated rig is closed")


def _small_transform(rng: np.random.Generator, translation: float, rotation: float
                     ) -> FloatArray:
    transform = np.eye(4)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    transform[:3, :3] = axis_angle_matrix(axis, float(rng.normal(0.0, rotation)))
    transform[:3, 3] = rng.normal(0.0, translation, 3)
    return transform
