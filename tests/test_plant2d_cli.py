"""`seqplan run MODEL --plant plant2d`, run for real (issue 11): the console script as a
subprocess, on virtual time and on (sped-up) real time, with its exit codes: 0 done, 1 not
done, 2 bad input (a missing or wrong layout, a wrong fault script), never a traceback."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

from console import seqplan
from PIL import Image, ImageSequence

ROOT = Path(__file__).resolve().parent.parent
SEQPLAN = Path(sys.executable).parent / "seqplan"
TIMEOUT = 120.0


def run(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    return seqplan("run", *args, "--no-journal", cwd=cwd, timeout=TIMEOUT)


def bad_input(result: subprocess.CompletedProcess[str]) -> str:
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert "Traceback" not in result.stderr
    return result.stderr


def test_the_assembly_cell_runs_to_done_on_the_plant_in_virtual_time() -> None:
    result = run(
        "examples/assembly_cell.yaml", "--plant", "plant2d", "--until", "done", "--virtual"
    )
    assert result.returncode == 0, (result.stdout, result.stderr)
    assert "assemble#1  done" in result.stdout
    assert "send_away ×1" in result.stdout and "Errors: none" in result.stdout


def test_a_fault_that_leaves_the_intention_in_error_exits_with_1(tmp_path: Path) -> None:
    faults = tmp_path / "lift.yaml"
    faults.write_text('faults:\n  - {when: "conveyor.between", lift: p1}\n', encoding="utf-8")
    result = run(
        "examples/conveyor_robot.yaml", "--plant", "plant2d", "--virtual", "--faults", str(faults)
    )
    assert result.returncode == 1, (result.stdout, result.stderr)
    assert "effect conveyor.arrive failed" in result.stdout


def test_real_time_keeps_pace_with_the_wall_clock() -> None:
    start = time.monotonic()
    result = run("examples/conveyor_robot.yaml", "--plant", "plant2d", "--speed", "4")
    took = time.monotonic() - start
    assert result.returncode == 0, (result.stdout, result.stderr)
    assert "deliver#1  done" in result.stdout
    assert took > 6.7 / 4 - 0.2  # about 6.7 simulated seconds, at four times real time


def test_a_model_without_a_layout_is_bad_input(tmp_path: Path) -> None:
    model = tmp_path / "cell.yaml"
    shutil.copy(ROOT / "examples" / "conveyor_robot.yaml", model)
    error = bad_input(run(str(model), "--plant", "plant2d", "--virtual"))
    assert (
        f"no plant2d layout for this model: {tmp_path / 'cell.plant2d.yaml'} does not exist"
        in error
    )
    layout = tmp_path / "other.yaml"
    layout.write_text("belts:\n  belt: {from: [0, 0], to: [1, 0]}\n", encoding="utf-8")
    error = bad_input(run(str(model), "--plant", "plant2d", "--layout", str(layout)))
    assert f"{layout}:2:3: belts.belt: needs speed" in error
    assert "the layout serves no variable of resource robot" in error


def test_a_discrete_fault_script_and_a_stray_layout_are_refused() -> None:
    error = bad_input(
        run(
            "examples/conveyor.yaml",
            "--plant",
            "plant2d",
            "--virtual",
            "--layout",
            "examples/conveyor_robot.plant2d.yaml",
        )
    )
    assert "examples/conveyor_robot.plant2d.yaml:19:" in error
    assert "`full:` names a variable of the model" in error and "'bin.full' is not one" in error
    error = bad_input(
        run(
            "examples/conveyor_robot.yaml",
            "--plant",
            "plant2d",
            "--virtual",
            "--faults",
            "docs/examples/lift.yaml",
        )
    )
    assert "docs/examples/lift.yaml:" in error and "unknown key" in error
    error = bad_input(run("examples/conveyor_robot.yaml", "--layout", "x.yaml"))
    assert "--layout goes with --plant plant2d" in error
    error = bad_input(run("examples/conveyor_robot.yaml", "--plant", "plant2d", "--watch"))
    assert "--watch runs on the discrete plant only" in error


def test_two_processes_with_the_same_seed_print_the_same_run(tmp_path: Path) -> None:
    """Across processes too (another hash seed each): the world, its faults and the plans
    are deterministic; only the planning times differ."""
    faults = tmp_path / "freeze.yaml"
    faults.write_text(
        'faults:\n  - {when: "camera.color != none", freeze: robot, for: 8s}\n', encoding="utf-8"
    )
    args = ["examples/conveyor_robot.yaml", "--plant", "plant2d", "--virtual", "--seed", "5"]

    def lines(hash_seed: str) -> list[str]:
        env = {k: v for k, v in os.environ.items() if k != "COLUMNS"}
        env["PYTHONHASHSEED"] = hash_seed
        result = subprocess.run(
            [str(SEQPLAN), "run", *args, "--no-journal", "--faults", str(faults)],
            capture_output=True,
            text=True,
            cwd=ROOT,
            check=False,
            env=env,
            timeout=TIMEOUT,
        )
        assert result.returncode == 0, result.stderr
        shown = result.stdout.splitlines()
        return [re.sub(r"in [0-9.]+ ms", "", line) for line in shown if "Plans:" not in line]

    first, second = lines("1"), lines("2")
    assert first == second
    assert any("resource robot is unavailable" in line for line in first)


def test_the_snapshot_and_the_animation_show_the_run(tmp_path: Path) -> None:
    png, gif = tmp_path / "last.png", tmp_path / "run.gif"
    result = run(
        "examples/conveyor_robot.yaml",
        "--plant",
        "plant2d",
        "--virtual",
        "--snapshot",
        str(png),
        "--record",
        str(gif),
        "--record-every",
        "60",
    )
    assert result.returncode == 0, (result.stdout, result.stderr)
    with Image.open(png) as picture:
        assert picture.format == "PNG" and picture.width == 960
        colours = picture.convert("RGB").getcolors(maxcolors=1 << 16)
        assert colours is not None and len(colours) > 4  # a picture, not a blank
    with Image.open(gif) as animation:
        assert animation.format == "GIF"
        frames = [frame.convert("RGB").tobytes() for frame in ImageSequence.Iterator(animation)]
    # 6.7 s at 0.5 s a frame, and the last frame: between 12 and 16 frames
    assert 12 <= len(frames) <= 16
    assert frames[-1] != frames[0]  # the product moved


def test_pictures_need_plant2d_and_a_folder_that_exists(tmp_path: Path) -> None:
    missing = tmp_path / "nowhere" / "last.png"
    stderr = bad_input(run("examples/conveyor_robot.yaml", "--snapshot", str(missing)))
    assert "--snapshot draws the plant2d cell: it needs --plant plant2d" in stderr
    started = time.monotonic()
    stderr = bad_input(
        run("examples/conveyor_robot.yaml", "--plant", "plant2d", "--record", str(missing))
    )
    assert f"cannot write {missing}: the folder {missing.parent} does not exist" in stderr
    assert time.monotonic() - started < 20  # refused before the run, not after it
    assert not missing.parent.exists()
