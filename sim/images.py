"""Camera frames a user can reuse (``--save-images DIR``), and frames for the report page.

Each frame a skill captured is saved in a layout like the TUM RGB-D benchmark's (documented in
``docs/images.md``)::

    DIR/rgb/000001.png          colour image as captured (8-bit RGB)
    DIR/depth/000001.png        depth, 16-bit, millimetres along the optical axis, 0 = no return
    DIR/detections/000001.png   the colour image with the execution's truss detections drawn
    DIR/camera/000001.json      intrinsics, camera pose, skill, execution and detections
    DIR/rgb.txt, depth.txt      "timestamp filename" per frame (TUM's association files)
    DIR/poses.txt               "timestamp tx ty tz qx qy qz qw" (TUM's trajectory format)

The timestamp is the frame's number (the simulator has no clock). The camera pose is the one the
robot reported with the image (what the perception used; in simulation it carries the rig's small
hand-eye calibration error), of the OpenCV optical frame in the robot base frame.

A detection is drawn where its tomatoes project into the frame and the depth image shows nothing
well in front of them: a truss the frame saw is boxed and labelled, one hidden in it (behind a
leaf) or outside it is not.
"""

from __future__ import annotations

import io
import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
from PIL import Image, ImageDraw
from scipy.spatial.transform import Rotation

from reasoner.errors import InputError
from skills.types import RGBDImage, TrussDetection, Vec3

DEPTH_SCALE = 1000.0
"""Depth PNG values per metre (millimetres)."""
_IN_FRONT = 0.05
"""A tomato counts as hidden in a frame where the depth image is this much nearer (m) than its
centre: something (a leaf) stands in front of it."""
_COLOURS = ((255, 235, 59), (0, 229, 255), (255, 255, 255), (118, 255, 3), (255, 64, 129))


@dataclass(frozen=True)
class CameraFrame:
    """One captured image, with the skill execution it belongs to and that execution's detections.

    Attributes:
        image: the RGB-D image with its intrinsics and camera pose.
        skill: the skill that captured it ("A", "B").
        execution: the execution's IRI in the world model (None when there is none, as for
            ``hypograph sim``).
        detections: the execution's truss detections, each with the label it is drawn with
            (e.g. ``detection/3``) and its IRI (or None).
    """

    image: RGBDImage
    skill: str
    execution: str | None
    detections: tuple[tuple[str, str | None, TrussDetection], ...] = ()


def _project(image: RGBDImage, points: Sequence[Vec3]) -> npt.NDArray[np.float64]:
    """Pixel column, row and camera depth of robot-frame ``points`` (one row each)."""
    pose = image.camera_pose
    k = image.intrinsics
    local = (np.asarray(points, dtype=np.float64) - pose[:3, 3]) @ pose[:3, :3]
    z = local[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = k.fx * local[:, 0] / z + k.cx
        v = k.fy * local[:, 1] / z + k.cy
    return np.column_stack([u, v, z])


def visible_tomatoes(image: RGBDImage, detection: TrussDetection) -> list[tuple[float, float]]:
    """The pixels of ``detection``'s tomatoes that ``image`` saw: in front of the camera,
    inside the image, and not hidden behind something nearer in the depth image."""
    k = image.intrinsics
    out = []
    for u, v, z in _project(image, detection.tomato_positions):
        if not (z > 0 and 0 <= u < k.width and 0 <= v < k.height):
            continue
        seen = float(image.depth[int(v), int(u)])
        if np.isfinite(seen) and 0 < seen < z - _IN_FRONT:
            continue
        out.append((float(u), float(v)))
    return out


def draw_detections(frame: CameraFrame) -> tuple[npt.NDArray[np.uint8], list[int]]:
    """The frame's colour image with each detection it saw boxed and labelled, and how many
    tomatoes of each detection it saw."""
    picture = Image.fromarray(np.ascontiguousarray(frame.image.rgb))
    draw = ImageDraw.Draw(picture)
    k = frame.image.intrinsics
    mark = max(2.0, k.width / 80)
    seen_counts = []
    for i, (label, _, detection) in enumerate(frame.detections):
        seen = visible_tomatoes(frame.image, detection)
        seen_counts.append(len(seen))
        if not seen:
            continue
        colour = _COLOURS[i % len(_COLOURS)]
        for u, v in seen:
            draw.ellipse((u - mark, v - mark, u + mark, v + mark), outline=colour)
        us, vs = [u for u, _ in seen], [v for _, v in seen]
        box = (min(us) - 2 * mark, min(vs) - 2 * mark, max(us) + 2 * mark, max(vs) + 2 * mark)
        draw.rectangle(box, outline=colour, width=max(1, round(mark / 2)))
        text = f"{label} ({detection.n_tomatoes})"
        left, top = box[0], max(0.0, box[1] - 11)
        draw.rectangle(draw.textbbox((left, top), text), fill=(0, 0, 0))
        draw.text((left, top), text, fill=colour)
    return np.asarray(picture, dtype=np.uint8), seen_counts


def png(pixels: npt.NDArray[np.generic]) -> bytes:
    """An image array as PNG bytes (8-bit RGB, or 16-bit grey for a ``uint16`` array)."""
    out = io.BytesIO()
    Image.fromarray(pixels).save(out, format="PNG")
    return out.getvalue()


def depth_millimetres(depth: npt.NDArray[np.float64]) -> npt.NDArray[np.uint16]:
    """Depth in metres as 16-bit millimetres; no return (0, NaN) and beyond 65.535 m is 0."""
    mm = np.where(np.isfinite(depth) & (depth > 0), np.rint(depth * DEPTH_SCALE), 0.0)
    mm[mm > np.iinfo(np.uint16).max] = 0
    return mm.astype(np.uint16)


def translation_quaternion(pose: npt.NDArray[np.float64]) -> tuple[list[float], list[float]]:
    """A 4x4 pose as its translation and its rotation's quaternion (x, y, z, w)."""
    return ([float(v) for v in pose[:3, 3]],
            [float(v) for v in Rotation.from_matrix(pose[:3, :3]).as_quat()])


def frame_record(frame: CameraFrame, number: int, seen: Sequence[int]) -> dict[str, object]:
    """The JSON of one frame: files, intrinsics, camera pose, skill, execution, detections."""
    k = frame.image.intrinsics
    pose = frame.image.camera_pose
    translation, quaternion = translation_quaternion(pose)
    name = f"{number:06d}.png"
    return {
        "frame": number, "timestamp": float(number),
        "rgb": f"rgb/{name}", "depth": f"depth/{name}", "detections_image": f"detections/{name}",
        "depth_scale": DEPTH_SCALE,
        "intrinsics": {"width": k.width, "height": k.height, "fx": k.fx, "fy": k.fy,
                       "cx": k.cx, "cy": k.cy},
        "camera_pose": {
            "frame": "robot base (x forward, z up, metres)",
            "camera": "optical frame (OpenCV: x right, y down, z along the optical axis)",
            "translation": translation, "quaternion_xyzw": quaternion,
            "matrix": [[float(v) for v in row] for row in pose],
        },
        "skill": frame.skill, "execution": frame.execution,
        "detections": [{"label": label, "id": iri, "position": [float(v) for v in d.position],
                        "tomatoes": d.n_tomatoes, "visible_tomatoes": n}
                       for (label, iri, d), n in zip(frame.detections, seen, strict=True)],
    }


def save_frames(folder: Path, frames: Sequence[CameraFrame]) -> list[Path]:
    """Save ``frames`` in the layout above; return the files of the images with detections drawn.

    Raises:
        InputError: a file that cannot be written.
    """
    lines: dict[str, list[str]] = {"rgb.txt": [], "depth.txt": [], "poses.txt": []}
    drawn_files = []
    try:
        for sub in ("rgb", "depth", "detections", "camera"):
            (folder / sub).mkdir(exist_ok=True)
        for number, frame in enumerate(frames, 1):
            drawn, seen = draw_detections(frame)
            record = frame_record(frame, number, seen)
            (folder / str(record["rgb"])).write_bytes(png(frame.image.rgb))
            (folder / str(record["depth"])).write_bytes(png(depth_millimetres(frame.image.depth)))
            drawn_file = folder / str(record["detections_image"])
            drawn_file.write_bytes(png(drawn))
            drawn_files.append(drawn_file)
            (folder / "camera" / f"{number:06d}.json").write_text(json.dumps(record, indent=2))
            translation, quaternion = translation_quaternion(frame.image.camera_pose)
            stamp = f"{number:.6f}"
            lines["rgb.txt"].append(f"{stamp} {record['rgb']}")
            lines["depth.txt"].append(f"{stamp} {record['depth']}")
            lines["poses.txt"].append(" ".join([stamp, *(f"{v:.6f}" for v in
                                                         [*translation, *quaternion])]))
        headers = {"rgb.txt": "# colour images (as captured)\n# timestamp filename",
                   "depth.txt": "# depth images (16-bit PNG, millimetres, 0 = no return)\n"
                                "# timestamp filename",
                   "poses.txt": "# camera poses in the robot base frame (optical frame, as "
                                "reported with each image)\n# timestamp tx ty tz qx qy qz qw"}
        for name, body in lines.items():
            (folder / name).write_text("\n".join([headers[name], *body]) + "\n")
    except OSError as error:
        raise InputError(f"cannot save images to {folder}: {error.strerror or error}") from None
    return drawn_files
