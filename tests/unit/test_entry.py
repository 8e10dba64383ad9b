"""The `coadapt` command: its launcher (bin/coadapt) starts Python once for the commands that
never load rclpy, the marks it sets for that are gone before any child process starts, and
the entry point turns a Ctrl-C anywhere after the interpreter's start-up into one line and
exit 130: during coadapt.cli's standard-library imports, which its own guard does not cover,
and during argument parsing."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tomllib
import types
from pathlib import Path

import pytest

import coadapt.cli
from coadapt.entry import BOOTSTRAP_DONE, BOOTSTRAP_HOOK, BOOTSTRAP_SKIPPED, main, restore_ros_bootstrap

ROOT = Path(__file__).resolve().parents[2]
# a Ctrl-C while coadapt.cli imports argparse (the first of its unguarded imports)
INTERRUPTED_IMPORT = """
import builtins, os, signal, sys
real_import = builtins.__import__
def interrupting_import(name, *args, **kwargs):
    if name == "argparse":
        os.kill(os.getpid(), signal.SIGINT)
    return real_import(name, *args, **kwargs)
builtins.__import__ = interrupting_import
from coadapt.entry import main
sys.exit(main())
"""


LAUNCHER = ROOT / "bin" / "coadapt"
# stands in for the interpreter beside the launcher: prints the marks it was started with
RECORDING_PYTHON = """#!/bin/sh
echo "done=${_ROS_WHEELS_BOOTSTRAP_COMPLETE-unset} skipped=${COADAPT_ROS_BOOTSTRAP_SKIPPED-unset} args=$*"
"""


def test_the_coadapt_command_is_the_launcher() -> None:
    setuptools = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]
    assert setuptools["script-files"] == ["bin/coadapt"]
    assert "scripts" not in tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]


def _launch(tmp_path: Path, *argv: str, env: dict[str, str] | None = None) -> str:
    """What the launcher, copied beside a recording python3, starts the interpreter with."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir(exist_ok=True)
    shutil.copy(LAUNCHER, bin_dir / "coadapt")
    (bin_dir / "python3").write_text(RECORDING_PYTHON)
    (bin_dir / "python3").chmod(0o755)
    base = {k: v for k, v in os.environ.items() if k not in (BOOTSTRAP_DONE, BOOTSTRAP_SKIPPED)}
    done = subprocess.run([str(bin_dir / "coadapt"), *argv], env={**base, **(env or {})}, capture_output=True,
                          text=True, timeout=60, check=True)
    return done.stdout.strip()


@pytest.mark.parametrize("command", ["plan", "configs", "ig", "traverse", "calibrate", "evaluate", "bench",
                                     "plan-demo"])
def test_the_launcher_skips_the_ros_re_exec_for_commands_without_ros(tmp_path: Path, command: str) -> None:
    line = _launch(tmp_path, command, "--json")
    assert line.startswith("done=1 skipped=1 args=-c ")
    assert line.endswith(f" {command} --json")


@pytest.mark.parametrize("command", ["run", "demo", "perturb", "--help", ""])
def test_the_launcher_starts_ros_commands_as_any_python(tmp_path: Path, command: str) -> None:
    line = _launch(tmp_path, *([command] if command else []))
    assert line.startswith("done=unset skipped=unset args=-c ")


def test_the_launcher_leaves_a_bootstrap_done_before_it_alone(tmp_path: Path) -> None:
    """Started from a process whose ROS set-up is done (LD_LIBRARY_PATH set), the mark is that
    process's: no skip is recorded, so coadapt.entry does not remove it."""
    assert _launch(tmp_path, "plan", env={BOOTSTRAP_DONE: "1"}).startswith("done=1 skipped=unset ")


def test_the_entry_gives_its_children_the_library_path_the_re_exec_would_have(
        monkeypatch: pytest.MonkeyPatch) -> None:
    hook = types.ModuleType(BOOTSTRAP_HOOK)
    hook.get_ros_paths = lambda: "/ros/libs:/prefix/lib"  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, BOOTSTRAP_HOOK, hook)
    monkeypatch.setenv(BOOTSTRAP_DONE, "1")
    monkeypatch.setenv(BOOTSTRAP_SKIPPED, "1")
    monkeypatch.delenv("LD_LIBRARY_PATH", raising=False)
    restore_ros_bootstrap()
    assert os.environ["LD_LIBRARY_PATH"] == "/ros/libs:/prefix/lib"
    assert os.environ[BOOTSTRAP_DONE] == "1" and BOOTSTRAP_SKIPPED not in os.environ


def test_without_the_hook_the_entry_leaves_its_children_to_bootstrap(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delitem(sys.modules, BOOTSTRAP_HOOK, raising=False)
    monkeypatch.setenv(BOOTSTRAP_DONE, "1")
    monkeypatch.setenv(BOOTSTRAP_SKIPPED, "1")
    restore_ros_bootstrap()
    assert BOOTSTRAP_DONE not in os.environ and BOOTSTRAP_SKIPPED not in os.environ


def test_a_child_of_a_skipped_start_loads_rclpy() -> None:
    """The whole chain on this venv: started as bin/coadapt starts `plan`, the entry's
    restore, then a child that imports rclpy (found only on the restored library path)."""
    pytest.importorskip("rclpy")
    code = ("import subprocess, sys; from coadapt.entry import restore_ros_bootstrap; restore_ros_bootstrap(); "
            "sys.exit(subprocess.run([sys.executable, '-c', 'import rclpy.impl.implementation_singleton']).returncode)")
    env = {**os.environ, BOOTSTRAP_DONE: "1", BOOTSTRAP_SKIPPED: "1"}
    env.pop("LD_LIBRARY_PATH", None)
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]


def test_the_entry_keeps_a_bootstrap_it_did_not_skip(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(BOOTSTRAP_DONE, "1")
    monkeypatch.delenv(BOOTSTRAP_SKIPPED, raising=False)
    restore_ros_bootstrap()
    assert os.environ[BOOTSTRAP_DONE] == "1"


def test_ctrl_c_while_the_cli_imports_is_one_line() -> None:
    result = subprocess.run([sys.executable, "-c", INTERRUPTED_IMPORT, "configs"], capture_output=True, text=True,
                            timeout=60)
    assert (result.returncode, result.stderr, result.stdout) == (130, "coadapt: interrupted\n", "")


def test_ctrl_c_while_parsing_the_arguments_is_one_line(monkeypatch: pytest.MonkeyPatch,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    def interrupted(command: str | None = None) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(coadapt.cli, "build_parser", interrupted)
    monkeypatch.setattr(sys, "argv", ["coadapt", "configs"])
    assert main() == 130
    assert capsys.readouterr().err == "coadapt: interrupted\n"
