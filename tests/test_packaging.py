from __future__ import annotations

from pathlib import Path

import calib
from calib.resources import cases_dir, find_case, template_dir


def test_templates_and_cases_are_found():
    assert (template_dir() / "aor.in").is_file()
    assert (template_dir() / "common" / "contact_edinburgh.in").is_file()
    assert (template_dir() / "probe" / "collide.in").is_file()
    assert (cases_dir() / "smoke" / "aor.yaml").is_file()
    assert find_case("smoke/aor").is_file()


def test_installed_wheel_ships_its_data():
    pkg = Path(calib.__file__).parent
    if "site-packages" in str(pkg):  # a non-editable install: data must be inside the package
        assert template_dir() == pkg / "templates"
        assert cases_dir() == pkg / "cases"


def test_optimisers_load_no_solver_code():
    import subprocess
    import sys

    code = (
        "import sys, calib.optimisers, calib.designs, calib.objectives; "
        "bad = [m for m in ('calib.decks', 'calib.runner', 'calib.simulation', 'meshio') if m in sys.modules]; "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_python_dash_m_calib_is_the_command():
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "calib", "--version"], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.startswith("calib "), out.stdout + out.stderr
