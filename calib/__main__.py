"""``python -m calib``: the ``calib`` command, for an environment whose scripts folder is
not on PATH, or a checkout put first on PYTHONPATH (the long flows run from a worktree)."""

from calib.cli import main

main()
