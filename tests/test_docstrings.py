"""Documented where users look (issue 16): every public class, function, method and property
of the extension has a docstring at runtime (``help()``) and in the stub (editors), and the
stub's come from the runtime ones where none was written by hand (docs/stub_docs.py)."""

import importlib.util
import inspect
from pathlib import Path

import coopdmp._core as core

ROOT = Path(__file__).resolve().parents[1]


def _stub_docs():
    spec = importlib.util.spec_from_file_location("stub_docs", ROOT / "docs" / "stub_docs.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_every_public_runtime_item_has_a_docstring():
    undocumented = []
    for name in core.__all__:
        obj = getattr(core, name)
        if not (inspect.isclass(obj) or callable(obj)):
            continue
        if not inspect.getdoc(obj):
            undocumented.append(name)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            for member, value in vars(obj).items():
                if member.startswith("_"):
                    continue
                if not (getattr(value, "__doc__", None) or "").strip():
                    undocumented.append(f"{name}.{member}")
    assert undocumented == []


def test_every_public_stub_item_has_a_docstring():
    sd = _stub_docs()
    assert [q for q, _ in sd.missing(sd.STUB.read_text())] == []


def test_the_generator_fills_a_missing_docstring_from_the_runtime():
    sd = _stub_docs()
    text = "class CooperativeTeam:\n    \"\"\"A team.\"\"\"\n\n    def scale_time(self, factor: float) -> None: ...\n"
    filled, left = sd.fill(text, core)
    assert left == [] and "Replay the team ``factor`` times slower" in filled
    assert sd.missing(filled) == []
    compile(filled, "stub", "exec")


def test_fit_report_fields_are_explained():
    from coopdmp.types import FitReport

    doc = inspect.getdoc(FitReport)
    for field in FitReport.__annotations__:
        assert f"{field} :" in doc, field
