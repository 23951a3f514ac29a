"""Pictures of an episode: frames saved in the documented layout (``--save-images``), the report
page (``run --html``, ``report --html``) loaded in a real browser, and ``hypograph graph``.

One episode serves the module: situation 2.3, episode 14 at 160 pixels, where a look at truss1
sees nothing and refutes a hypothesis before two more looks find truss1 and truss2.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image
from scipy.spatial.transform import Rotation

from reasoner.cli import main
from reasoner.world_model import open_world_model
from sim.images import depth_millimetres, visible_tomatoes
from skills.types import Intrinsics, RGBDImage, TrussDetection

needs_dot = pytest.mark.skipif(shutil.which("dot") is None,
                               reason="Graphviz's dot is not installed (apt-get install graphviz)")
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.fixture(scope="module")
def episode(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    if shutil.which("dot") is None:
        pytest.skip("Graphviz's dot is not installed (apt-get install graphviz): run --html "
                    "draws the world model")
    folder = tmp_path_factory.mktemp("episode")
    store, images, page = folder / "wm", folder / "frames", folder / "run.html"
    # the paper's planner: a look refutes a hypothesis on the way
    argv = ["run", "--scenario", "2.3", "--episode", "14", "--planner", "paper", "--width", "160",
            "--json", "--store", str(store), "--save-images", str(images), "--html", str(page)]
    out = folder / "report.json"
    with pytest.MonkeyPatch.context() as mp:
        lines: list[str] = []
        mp.setattr("builtins.print", lambda *a, **k: lines.append(" ".join(map(str, a))))
        assert main(argv) == 0
    out.write_text("\n".join(lines))
    return {"folder": folder, "store": store, "images": images, "page": page,
            "report": json.loads(out.read_text())}


def _lines(path: Path) -> list[list[str]]:
    return [line.split() for line in path.read_text().splitlines() if not line.startswith("#")]


def test_saved_frames_follow_the_documented_layout(episode: dict[str, Any]) -> None:
    images: Path = episode["images"]
    rgb, depth, poses = (_lines(images / n) for n in ("rgb.txt", "depth.txt", "poses.txt"))
    frames = sorted((images / "camera").glob("*.json"))
    assert len(frames) == len(rgb) == len(depth) == len(poses) == episode["report"]["viewpoints"]
    assert episode["report"]["images"] == [str(images / "detections" / f"{i:06d}.png")
                                           for i in range(1, len(frames) + 1)]
    for (stamp, rgb_file), (stamp_d, depth_file), pose, frame_file in zip(
            rgb, depth, poses, frames, strict=True):
        frame = json.loads(frame_file.read_text())
        assert stamp == stamp_d == pose[0] == f"{frame['timestamp']:.6f}"
        assert (rgb_file, depth_file) == (frame["rgb"], frame["depth"])
        colour = Image.open(images / rgb_file)
        assert (colour.mode, colour.size) == ("RGB", (160, 120))
        metres = np.asarray(Image.open(images / depth_file))
        assert metres.dtype == np.uint16 and metres.shape == (120, 160)
        seen = metres[metres > 0]
        assert 200 < np.median(seen) < 2500  # millimetres: the plant stands 0.2-2.5 m away
        k = frame["intrinsics"]
        assert (k["width"], k["height"], k["cx"], k["cy"]) == (160, 120, 79.5, 59.5)
        pose_matrix = np.array(frame["camera_pose"]["matrix"])
        translation = [float(v) for v in pose[1:4]]
        quaternion = [float(v) for v in pose[4:8]]
        assert np.allclose(pose_matrix[:3, 3], translation, atol=1e-6)
        assert np.allclose(Rotation.from_quat(quaternion).as_matrix(), pose_matrix[:3, :3],
                           atol=1e-5)


def test_each_frame_draws_the_detections_it_saw(episode: dict[str, Any]) -> None:
    images: Path = episode["images"]
    drawn_some = blank = 0
    for frame_file in sorted((images / "camera").glob("*.json")):
        frame = json.loads(frame_file.read_text())
        raw = np.asarray(Image.open(images / frame["rgb"]))
        drawn = np.asarray(Image.open(images / frame["detections_image"]))
        seen = [d for d in frame["detections"] if d["visible_tomatoes"]]
        if seen:
            drawn_some += 1
            assert (raw != drawn).any(), frame_file.name
            assert all(d["label"].startswith("detection/") and d["id"].endswith(d["label"])
                       for d in frame["detections"])
        else:
            blank += 1
            assert (raw == drawn).all(), frame_file.name
    assert drawn_some and blank  # the empty look (execution 2) saw no detection of its own


def test_depth_is_written_in_millimetres_with_zero_for_no_return() -> None:
    depth = np.array([[0.5, np.nan], [0.0, 70.0]])
    assert depth_millimetres(depth).tolist() == [[500, 0], [0, 0]]


def test_a_tomato_behind_a_leaf_or_the_camera_is_not_drawn() -> None:
    # camera at the origin looking along +x of the robot frame (optical z = robot x)
    pose = np.eye(4)
    pose[:3, :3] = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]
    depth = np.full((40, 40), 1.0)
    image = RGBDImage(np.zeros((40, 40, 3), dtype=np.uint8), depth,
                      Intrinsics(40.0, 40.0, 19.5, 19.5, 40, 40), pose)
    truss = TrussDetection((1.0, 0.0, 0.0), 0.0, 2, ((1.0, 0.0, 0.0), (-1.0, 0.0, 0.0)))
    assert visible_tomatoes(image, truss) == [(19.5, 19.5)]  # the one behind the camera is not
    depth[:] = 0.8  # a leaf 20 cm in front of it
    assert visible_tomatoes(image, truss) == []


def _page_images(page: Path) -> list[str]:
    return re.findall(r'<img [^>]*src="data:image/(png|svg\+xml);base64,', page.read_text())


def test_the_run_page_holds_frames_picture_decisions_hypotheses_and_score(
        episode: dict[str, Any]) -> None:
    text = episode["page"].read_text()
    report = episode["report"]
    assert _page_images(episode["page"]).count("png") == report["viewpoints"]
    assert _page_images(episode["page"]).count("svg+xml") == 1  # the world-model picture
    decisions = text[text.index("<h2>Decisions</h2>"):text.index("<h2>Hypotheses</h2>")]
    with open_world_model(store=episode["store"]) as wm:
        _, rows = wm.run_query("SELECT (COUNT(?d) AS ?n) WHERE { GRAPH ?g { ?d a "
                               "<https://w3id.org/hypograph/core#Decision> } }",
                               named_graphs=wm.graphs())
    recorded = int(rows[0]["n"].value)
    numbers = re.findall(r"<tr><td>(\d+)</td>", decisions)
    assert numbers == [str(i) for i in range(1, recorded + 1)]  # every decision, in order
    # the atoms with their IRIs shortened, the refutation among them
    assert re.search(r"refuted\(family/\d+/hypothesis/\d+,execution/\d+/region/\d+,truss\d\)",
                     decisions)
    assert "select_looked_regions" in decisions
    hypotheses = text[text.index("<h2>Hypotheses</h2>"):text.index("<h2>Skills</h2>")]
    assert "<td>refuted</td>" in hypotheses and "<td>confirmed</td>" in hypotheses
    assert "<td>after Skills A and B</td><td>true</td><td>1.00</td><td>1.00</td>" in text


def test_the_stored_page_finds_the_saved_frames_and_says_which_are_gone(
        episode: dict[str, Any], tmp_path: Path) -> None:
    page = tmp_path / "stored.html"
    assert main(["report", "--store", str(episode["store"]), "--html", str(page)]) == 0
    frames = episode["report"]["viewpoints"]
    assert _page_images(page).count("png") == frames
    gone = episode["images"] / "detections" / "000001.png"
    kept = gone.read_bytes()
    gone.unlink()
    try:
        assert main(["report", "--store", str(episode["store"]), "--html", str(page)]) == 0
    finally:
        gone.write_bytes(kept)
    assert _page_images(page).count("png") == frames - 1
    assert f"1 saved frame file(s) no longer exist (the first: {gone.resolve()})" in page.read_text()


def test_a_page_without_saved_frames_says_so(tmp_path: Path) -> None:
    store, page = tmp_path / "wm", tmp_path / "page.html"
    if shutil.which("dot") is None:
        pytest.skip("Graphviz's dot is not installed")
    assert main(["run", "--scenario", "1", "--width", "80", "--json", "--store", str(store)]) == 0
    assert main(["report", "--store", str(store), "--html", str(page)]) == 0
    assert "No camera frames: none were saved for this task" in page.read_text()
    assert _page_images(page) == ["svg+xml"]


def _browser(page: Path, tmp_path: Path) -> tuple[list[str], Path]:
    """Load ``page`` in headless Chromium: the load state of every image, and a screenshot.

    An image counts as loaded when the browser decoded it down to its last row (drawn on a
    canvas, that row has pixels): a truncated PNG has a size but no last row. A control image
    that cannot load (a PNG data URI of 3 bytes) is appended, so the check shows it can fail:
    its state is the last one.
    """
    probe = tmp_path / f"probe-{page.name}"
    probe.write_text(page.read_text().replace("</body>", """<img src="data:image/png;base64,AAAA">
<script>
addEventListener("load", () => { for (const i of document.images) {
  let state = i.complete && i.naturalWidth > 0 ? "loaded" : "broken";
  if (state === "loaded") {
    const c = document.createElement("canvas");
    c.width = i.naturalWidth; c.height = i.naturalHeight;
    const g = c.getContext("2d"); g.drawImage(i, 0, 0);
    const row = g.getImageData(0, c.height - 1, c.width, 1).data;
    if (!row.some((v, k) => k % 4 === 3 && v > 0)) state = "truncated";
  }
  i.setAttribute("data-state", state); } });
</script></body>"""))
    shot = tmp_path / f"{page.stem}.png"
    dom = subprocess.run([str(CHROMIUM), "--headless", "--no-sandbox", "--disable-gpu",
                          "--hide-scrollbars", "--virtual-time-budget=10000",
                          "--window-size=1280,2400", f"--screenshot={shot}", "--dump-dom",
                          probe.as_uri()], capture_output=True, text=True, timeout=120,
                         check=True).stdout
    return re.findall(r'data-state="(\w+)"', dom), shot


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (apt-get install chromium)")
def test_the_page_loads_in_a_browser_with_every_image(episode: dict[str, Any],
                                                      tmp_path: Path) -> None:
    states, shot = _browser(episode["page"], tmp_path)
    # every frame and the world-model picture loaded; the control image did not
    assert states == ["loaded"] * (episode["report"]["viewpoints"] + 1) + ["broken"]
    screenshot = np.asarray(Image.open(shot).convert("RGB"))
    assert screenshot.shape == (2400, 1280, 3)
    assert screenshot.std() > 20  # not a blank page: frames and the picture are drawn


@needs_dot
@pytest.mark.parametrize(("suffix", "start"), [(".svg", b"<?xml"), (".png", b"\x89PNG"),
                                               (".html", b"<!DOCTYPE html>"),
                                               (".dot", b"digraph world_model")])
def test_graph_writes_the_picture_in_the_format_of_its_suffix(
        episode: dict[str, Any], tmp_path: Path, suffix: str, start: bytes) -> None:
    out = tmp_path / f"world{suffix}"
    assert main(["graph", "--store", str(episode["store"]), "--out", str(out)]) == 0
    assert out.read_bytes().startswith(start)


def test_graph_without_dot_is_one_line_and_writes_nothing(
        episode: dict[str, Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("PATH", str(tmp_path))
    out = tmp_path / "world.svg"
    assert main(["graph", "--store", str(episode["store"]), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "needs Graphviz's dot program, which is not on PATH" in err
    assert not out.exists()
    page = tmp_path / "page.html"
    assert main(["run", "--html", str(page), "--store", str(tmp_path / "wm")]) == 1
    assert "Graphviz's dot" in capsys.readouterr().err
    assert not page.exists() and not (tmp_path / "wm").exists()  # refused before it ran


def test_saving_into_a_folder_of_earlier_frames_is_refused(
        episode: dict[str, Any], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sim", "--scenario", "1", "--save-images", str(episode["images"])]) == 1
    assert "holds the frames of an earlier run (rgb.txt)" in capsys.readouterr().err


def test_sim_saves_the_frames_of_one_skill(tmp_path: Path) -> None:
    images = tmp_path / "frames"
    assert main(["sim", "--scenario", "1", "--width", "80", "--save-images", str(images)]) == 0
    frames = [json.loads(f.read_text()) for f in sorted((images / "camera").glob("*.json"))]
    assert frames and all(f["skill"] == "A" and f["execution"] is None for f in frames)
    assert {d["label"] for f in frames for d in f["detections"]} >= {"truss 1"}
