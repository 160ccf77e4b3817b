"""Documented where users look (issue 16): every public class, function, method and property
of the extension has a docstring at runtime (``help()``) and in the stub (editors), and the
stub's come from the runtime ones where none was written by hand (docs/stub_docs.py)."""

import ast
import importlib.util
import inspect
import re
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


# The numpydoc standard (issue 16): every public callable with parameters (besides self) lists
# each one in a ``Parameters`` section and, when it returns something other than None (its stub
# annotation, or its own for pure Python), has a ``Returns`` section. A class's constructor
# parameters belong in the class docstring (numpydoc's convention; ``help(Class)`` shows them
# first).

#: Names exempt from the standard: none (kept so that an exemption has to be written here, in
#: review, with its reason).
NOT_YET_STANDARD: set[str] = set()

_SECTION_RULE = re.compile(r"^-{3,}$")


def _sections(doc: str) -> dict[str, list[str]]:
    """The numpydoc sections of ``doc`` (a cleaned docstring): title -> its lines."""
    lines = doc.split("\n")
    out: dict[str, list[str]] = {}
    current = None
    for k, line in enumerate(lines):
        nxt = lines[k + 1] if k + 1 < len(lines) else ""
        if line.strip() and not line.startswith(" ") and _SECTION_RULE.match(nxt.strip()) \
                and len(nxt.strip()) == len(line.strip()):
            current = line.strip()
            out[current] = []
            continue
        if current is not None and not _SECTION_RULE.match(line.strip()):
            out[current].append(line)
    return out


def documented_parameters(doc: str, constructor: bool = False) -> set[str]:
    """Names a ``Parameters`` section lists: its unindented entry lines, ``name : type`` or
    ``name1, name2 : type`` (stars of ``*args`` / ``**kwargs`` dropped). A class's constructor
    may list them as ``Attributes`` instead (a dataclass, whose fields are its parameters)."""
    names = set()
    sections = _sections(doc)
    lines = sections.get("Parameters", []) + (sections.get("Attributes", []) if constructor else [])
    for line in lines:
        if not line.strip() or line.startswith(" "):
            continue
        head = line.split(" : ")[0]
        names.update(n.strip().lstrip("*") for n in head.split(","))
    return names


def _stub_returns() -> dict[str, set[str]]:
    """qualname -> the return annotations of its stub definitions (several for overloads)."""
    tree = ast.parse((ROOT / "python" / "coopdmp" / "_core.pyi").read_text())
    out: dict[str, set[str]] = {}

    def walk(body, prefix):
        for node in body:
            if isinstance(node, ast.ClassDef):
                walk(node.body, prefix + node.name + ".")
            elif isinstance(node, ast.FunctionDef):
                ret = ast.unparse(node.returns) if node.returns is not None else "None"
                out.setdefault(prefix + node.name, set()).add(ret)

    walk(tree.body, "")
    # The stub's private base classes document the members of the classes deriving from them.
    for q in list(out):
        for base, runtime in _stub_docs().BASES.items():
            if q.startswith(base + "."):
                out.setdefault(runtime + q[len(base):], set()).update(out[q])
    return out


def _parameters(obj) -> list[str]:
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return []
    return [p.name for p in sig.parameters.values() if p.name not in ("self", "cls", "$self")]


def _returns_something(obj, qualname: str, stub: dict[str, set[str]]) -> bool:
    if qualname in stub:
        return any(r != "None" for r in stub[qualname])
    try:
        ret = inspect.signature(obj).return_annotation
    except (TypeError, ValueError):
        return False
    return ret not in (None, "None", inspect.Signature.empty)


def public_callables():
    """(qualname, object, is_constructor) of every public function, class (its constructor)
    and method of ``coopdmp._core`` and ``coopdmp.__all__``, but exceptions and
    NOT_YET_STANDARD."""
    import coopdmp

    seen = set()
    for module, names in ((core, core.__all__), (coopdmp, coopdmp.__all__)):
        for name in names:
            obj = getattr(module, name)
            if id(obj) in seen or name in NOT_YET_STANDARD or name.startswith("_"):
                continue
            seen.add(id(obj))
            if inspect.isclass(obj):
                if issubclass(obj, BaseException):
                    continue
                yield name, obj, True
                for member, value in vars(obj).items():
                    if member.startswith("_") or isinstance(value, property):
                        continue
                    if inspect.isdatadescriptor(value) or inspect.isgetsetdescriptor(value):
                        continue
                    func = getattr(obj, member)
                    if callable(func):
                        yield f"{name}.{member}", func, False
            elif callable(obj):
                yield name, obj, False


def gaps_of(qual: str, obj, ctor: bool, returns: bool) -> list[str]:
    """What the docstring of ``obj`` lacks: a Parameters section, a parameter of its signature,
    a Returns section when ``returns``."""
    params = _parameters(obj)
    if not params:
        return []  # a property-like call: its one-line summary says what it gives
    doc = inspect.getdoc(obj) or ""
    listed = documented_parameters(doc, constructor=ctor)
    if not listed:
        gaps = [f"{qual}: no Parameters section"]
    else:
        gaps = [f"{qual}: parameter {p} not documented" for p in params if p not in listed]
    sections = _sections(doc)
    if returns and not ctor and "Returns" not in sections and "Yields" not in sections:
        gaps.append(f"{qual}: no Returns section")
    return gaps


def numpydoc_gaps() -> list[str]:
    stub = _stub_returns()
    gaps = []
    for qual, obj, ctor in public_callables():
        gaps += gaps_of(qual, obj, ctor, _returns_something(obj, qual, stub))
    return gaps


def test_every_public_callable_documents_its_parameters_and_return():
    assert numpydoc_gaps() == []


def _stub_docstrings() -> dict[str, str]:
    """qualname -> docstring of every documented stub item; a class's members include those of
    its stub base classes (``_Dmp``) that it does not define itself."""
    tree = ast.parse((ROOT / "python" / "coopdmp" / "_core.pyi").read_text())
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    out: dict[str, str] = {}

    def members(cls: ast.ClassDef):
        for node in cls.body:
            if isinstance(node, ast.FunctionDef):
                yield node
        for base in cls.bases:
            if isinstance(base, ast.Name) and base.id in classes:
                yield from members(classes[base.id])

    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and ast.get_docstring(node):
            out.setdefault(node.name, ast.get_docstring(node))
        if isinstance(node, ast.ClassDef):
            for m in members(node):
                if ast.get_docstring(m):
                    out.setdefault(f"{node.name}.{m.name}", ast.get_docstring(m))
    return out


def test_the_stub_documents_the_same_parameters():
    """What editors show (the stub) lists every parameter too, like ``help()``."""
    docs = _stub_docstrings()
    gaps = []
    for qual, obj, ctor in public_callables():
        if qual not in docs:
            continue  # pure Python: the module is its own stub
        # The stub may document a constructor in the class or in its ``__new__``/``__init__``.
        doc = "\n".join(docs.get(q, "") for q in (qual, f"{qual}.__new__", f"{qual}.__init__")
                        if ctor or q == qual)
        listed = documented_parameters(doc, constructor=ctor)
        gaps += [f"{qual}: parameter {p} not in the stub's docstring"
                 for p in _parameters(obj) if p not in listed]
    assert gaps == []


def test_the_standard_fails_on_a_missing_parameter_or_section():
    def move(x, y, z=1, *, speed=None, **options):
        """Move.

        Parameters
        ----------
        x : float
            Metres.
        y, z : int, default 1
            Counts.
        speed : float, optional
            m/s.
        **options
            Passed on.

        Returns
        -------
        float
        """

    assert gaps_of("move", move, False, True) == []
    assert documented_parameters(inspect.getdoc(move)) == {"x", "y", "z", "speed", "options"}
    move.__doc__ = move.__doc__.replace("y, z : int", "y : int")
    assert gaps_of("move", move, False, True) == ["move: parameter z not documented"]
    move.__doc__ = move.__doc__.split("Returns")[0]
    assert gaps_of("move", move, False, True)[-1] == "move: no Returns section"
    move.__doc__ = "Move by ``x``, ``y`` and ``z``."
    assert gaps_of("move", move, False, False) == ["move: no Parameters section"]
