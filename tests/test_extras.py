"""Optional extras: the core runs on numpy alone; what needs more names the extra to install.

matplotlib is made unimportable in a child interpreter (``sys.modules["matplotlib"] = None`` makes
every ``import matplotlib`` raise ImportError), so these tests do not depend on what this
environment has installed.
"""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import coopdmp
from coopdmp._extras import EXTRAS, MissingExtraError, require

ROOT = Path(__file__).resolve().parents[1]
NO_MATPLOTLIB = "import sys; sys.modules['matplotlib'] = None; sys.modules['matplotlib.pyplot'] = None\n"


def child(code: str, *args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", NO_MATPLOTLIB + code, *args],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=cwd,
    )


def test_extras_table_matches_pyproject():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    optional = meta["optional-dependencies"]
    for extra, packages in EXTRAS.items():
        listed = [req.split(">")[0].split("=")[0].split("<")[0].strip() for req in optional[extra]]
        assert list(packages) == listed, extra
    # The core installs numpy and nothing else.
    assert [d.split(">")[0] for d in meta["dependencies"]] == ["numpy"]
    # The test extra brings every optional package the tests use.
    test_pkgs = {req.split(">")[0] for req in optional["test"]}
    assert {p for pkgs in EXTRAS.values() for p in pkgs} <= test_pkgs


def test_require_names_the_module_and_the_extra():
    with pytest.raises(MissingExtraError) as err:
        require("coopdmp_no_such_module", "plot", "coopdmp.plot")
    assert err.value.module == "coopdmp_no_such_module"
    assert err.value.extra == "plot"
    assert "pip install 'coopdmp[plot]'" in str(err.value)
    assert isinstance(err.value, ImportError)


def test_require_refuses_an_unknown_extra():
    with pytest.raises(ValueError, match="extra: expected one of plot, distributed, ros, sweep, viz, video, got 'plots'"):
        require("numpy", "plots", "x")


def test_core_works_without_matplotlib():
    code = (
        "import numpy as np, coopdmp\n"
        "t = np.linspace(0, 1, 201); y = np.stack([t**2, np.sin(t)], axis=1)\n"
        "d = coopdmp.DiscreteDMP(2, 20); d.fit(t, y); r = d.rollout(dt=0.01)\n"
        "assert np.allclose(r.x[-1], y[-1], atol=0.05), r.x[-1]\n"
        "assert 'matplotlib' not in [m for m in sys.modules if sys.modules[m] is not None]\n"
        "print('ok')\n"
    )
    out = child(code)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


def test_plot_without_matplotlib_names_the_plot_extra():
    out = child("import coopdmp.plot\n")
    assert out.returncode != 0
    assert "MissingExtraError" in out.stderr
    assert "coopdmp.plot needs the optional package 'matplotlib'" in out.stderr
    assert "pip install 'coopdmp[plot]'" in out.stderr


@pytest.mark.parametrize("command", [["reproduce", "fig2"], ["demo"]])
def test_cli_without_matplotlib_exits_2_naming_the_extra(tmp_path, command):
    code = "from coopdmp.cli import main\nsys.exit(main(sys.argv[1:]))\n"
    out = child(code, *command, "--out", str(tmp_path))
    assert out.returncode == 2, out.stderr
    assert f"coopdmp {command[0]}: coopdmp {command[0]}" in out.stderr or "needs the optional" in out.stderr
    assert "pip install 'coopdmp[plot]'" in out.stderr
    assert not any(tmp_path.glob("*.png"))


def test_version_flag():
    from coopdmp.cli import main

    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0


def test_version_flag_prints_the_package_version(capsys):
    from coopdmp.cli import main

    with pytest.raises(SystemExit):
        main(["--version"])
    assert capsys.readouterr().out.strip() == f"coopdmp {coopdmp.__version__}"
