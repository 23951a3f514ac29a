"""The import walls: the reasoning runs without the simulator, the skills without both.

Each check runs in a fresh interpreter with the forbidden packages blocked (a ``None`` entry in
``sys.modules`` makes their import fail), and walks the package, so a new module is covered
without touching this file.
"""

from __future__ import annotations

import re
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

IMPORTS_SIM = re.compile(r"^\s*(from|import) (sim|pybullet)\b", re.MULTILINE)


def _run_blocked(blocked: list[str], body: str) -> subprocess.CompletedProcess[str]:
    script = "\n".join([
        "import sys",
        f"sys.path.insert(0, {str(ROOT)!r})",
        *(f"sys.modules[{name!r}] = None" for name in blocked),
        "import importlib, pkgutil",
        "",
        "def walk(name, skip=()):",
        "    package = importlib.import_module(name)",
        "    found = [name]",
        "    for info in pkgutil.walk_packages(package.__path__, name + '.'):",
        "        if info.name not in skip:",
        "            importlib.import_module(info.name)",
        "            found.append(info.name)",
        "    return found",
        "",
        textwrap.dedent(body),
    ])
    return subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          cwd=ROOT, timeout=300)


def test_every_reasoner_module_imports_and_decides_with_sim_and_pybullet_blocked() -> None:
    # Everything but the command line, which loads sim on demand for its simulator jobs.
    result = _run_blocked(["sim", "pybullet"], """
        modules = walk("reasoner", skip={"reasoner.cli"})
        assert "reasoner.rig_skills" in modules and "reasoner.query_machine" in modules, modules

        from reasoner.query_machine import QueryMachine
        from reasoner.world_model import WorldModel
        from tests.reasoner.fake_world import FakeTruss, FakeWorld

        world = FakeWorld([FakeTruss((0.87, 0, 0.36)), FakeTruss((0.87, 0, 0.58)),
                           FakeTruss((0.87, 0, 0.80))])
        wm = WorldModel()
        plant = wm.load_plant("three_truss")
        wm.set_plant_pose(plant, [0.95, 0.0])
        outcome = QueryMachine(wm, plant, world.executors()).run(wm.start_task(plant))
        assert outcome.status == "done", outcome.status
        assert not any(m == "sim" or m.startswith(("sim.", "pybullet")) for m in sys.modules
                       if sys.modules[m] is not None)
        print(len(modules), "modules")
    """)
    assert result.returncode == 0, result.stderr
    assert "modules" in result.stdout


def test_every_skills_module_imports_with_the_reasoner_and_the_simulator_blocked() -> None:
    result = _run_blocked(["reasoner", "sim", "pybullet"], """
        modules = walk("skills")
        assert {"skills.base", "skills.types", "skills.errors"} <= set(modules), modules

        from skills.perception import TrussPerception
        from skills.scan import ScanConfig, ScanSkill

        skill = ScanSkill(TrussPerception())
        skill.configure(ScanConfig(stem_axis=(0.95, 0.0), z_low=0.3, z_high=1.1, fov=(1.21, 0.96)))
        assert skill.planned()
        print(len(modules), "modules")
    """)
    assert result.returncode == 0, result.stderr
    assert "modules" in result.stdout


def test_only_the_command_line_imports_sim_or_pybullet_in_reasoner_and_skills() -> None:
    importing = sorted(
        str(path.relative_to(ROOT))
        for folder in ("reasoner", "skills")
        for path in (ROOT / folder).rglob("*.py")
        if IMPORTS_SIM.search(path.read_text(encoding="utf-8"))
    )
    assert importing == ["reasoner/cli.py"]
