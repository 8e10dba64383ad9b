"""The `coadapt` command's entry point (bin/coadapt runs `run`): so small that it catches
Ctrl-C before anything else is imported, as coadapt.cli's own guard cannot for the
standard-library imports above it and for argument parsing (a KeyboardInterrupt traceback
otherwise). Only the interpreter's own start-up, before this module runs, is left (about
20 ms). A `plan` forks its Storm helper here, before the heavy imports, and ends without
Python's teardown of the modules it loaded (~25 ms of a cold plan) once its output is out."""

import contextlib
import os
import sys
from typing import NoReturn

EXIT_INTERRUPTED = 130  # 128 + SIGINT, as coadapt.cli exits on Ctrl-C
BOOTSTRAP_DONE = "_ROS_WHEELS_BOOTSTRAP_COMPLETE"  # the ROS wheels' start-up hook's own mark
BOOTSTRAP_SKIPPED = "COADAPT_ROS_BOOTSTRAP_SKIPPED"  # set with it by bin/coadapt
BOOTSTRAP_HOOK = "ros_wheels_bootstrapper"  # the hook's module, imported by its .pth at start-up


def restore_ros_bootstrap() -> None:
    """Finish what bin/coadapt's skip of the ROS wheels' re-exec left out, for the processes
    this one starts: the library path the hook's re-exec would have set (its own function
    computes it), so that they start as they would have under the re-exec, without one of their
    own. Without the hook, both marks go and each child bootstraps itself."""
    if os.environ.pop(BOOTSTRAP_SKIPPED, None) is None:
        return
    ros_paths = getattr(sys.modules.get(BOOTSTRAP_HOOK), "get_ros_paths", None)
    if callable(ros_paths):
        os.environ["LD_LIBRARY_PATH"] = ros_paths()
    else:
        os.environ.pop(BOOTSTRAP_DONE, None)


def _is_plan() -> bool:
    return sys.argv[1:2] == ["plan"]


def main() -> int:
    restore_ros_bootstrap()
    helper = None
    try:
        if _is_plan():  # one plan: Storm's import overlaps the rest (storm_helper)
            from adaptation_manager.planning.background import use_helper
            from adaptation_manager.planning.storm_helper import StormHelper
            helper = StormHelper.start(preload=("adaptation_manager.planning.reconfiguration",))
            use_helper(helper)
        from coadapt.cli import main as run_command_line
        return run_command_line()
    except KeyboardInterrupt:
        print("coadapt: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    finally:
        if helper is not None:
            helper.close()


def run() -> NoReturn:
    """`main()` as the process: its exit status, and for `plan` (which holds no files open for
    writing and leaves no process behind: its helper ends when the pipes close) an exit
    without the interpreter's teardown once stdout and stderr are flushed."""
    status = main()
    if _is_plan():
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(OSError, ValueError):  # a reader that went away: main said so
                stream.flush()
        os._exit(status)
    sys.exit(status)
