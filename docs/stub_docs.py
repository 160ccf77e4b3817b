"""Keeps the docstrings of ``python/coopdmp/_core.pyi`` complete.

The documentation of the extension is written once, as the ``///`` comments of the Rust bindings
(what ``help()`` shows at runtime). Where a public class, function, method or property of the
stub has no docstring of its own, this script copies the runtime one into the stub, so editors
that read the stub show the same text.

    python docs/stub_docs.py --write   # fill the missing docstrings from the built module
    python docs/stub_docs.py --check   # exit 1, listing them, if any is missing
    python docs/stub_docs.py --refresh DiscreteDMP.fit ...   # recopy these from the runtime

Hand-written stub docstrings (longer numpydoc sections, overload notes) are left as they are.
"""

from __future__ import annotations

import argparse
import ast
import inspect
import sys
import textwrap
from pathlib import Path

STUB = Path(__file__).resolve().parents[1] / "python" / "coopdmp" / "_core.pyi"


#: Stub-only base classes whose members document the runtime classes deriving from them: the
#: runtime class whose docstrings they take.
BASES = {"_Dmp": "DiscreteDMP"}


def _public(name: str) -> bool:
    return not name.startswith("_") or name == "__new__" or name in BASES


def _is_setter(node: ast.FunctionDef) -> bool:
    return any(isinstance(d, ast.Attribute) and d.attr == "setter" for d in node.decorator_list)


def _is_overload(node: ast.FunctionDef) -> bool:
    return any(isinstance(d, ast.Name) and d.id == "overload" for d in node.decorator_list)


def runtime_doc(core, qualname: str) -> str | None:
    """The runtime docstring of ``Class.member`` or ``name`` (a ``__new__`` takes its class's)."""
    parts = qualname.split(".")
    parts[0] = BASES.get(parts[0], parts[0])
    obj = core
    for p in parts:
        if p == "__new__":
            break
        obj = getattr(obj, p, None)
        if obj is None:
            return None
    doc = inspect.getdoc(obj)
    return doc.strip() if doc and doc.strip() else None


def targets(tree: ast.Module):
    """(qualname, node) of every public def and class that needs a docstring: setters and all
    but the last overload of a name are covered by their property and last overload."""
    out = []

    def walk(body, prefix):
        defs = [n for n in body if isinstance(n, (ast.FunctionDef, ast.ClassDef))]
        for k, node in enumerate(defs):
            if not _public(node.name):
                continue
            if node.name in BASES:  # the base itself is not public; its members are
                walk(node.body, node.name + ".")
                continue
            if isinstance(node, ast.FunctionDef):
                if _is_setter(node):
                    continue
                later = [m for m in defs[k + 1:] if m.name == node.name]
                if _is_overload(node) and later:
                    continue
            out.append((prefix + node.name, node))
            if isinstance(node, ast.ClassDef):
                walk(node.body, prefix + node.name + ".")

    walk(tree.body, "")
    return out


def missing(text: str) -> list[tuple[str, ast.AST]]:
    return [(q, n) for q, n in targets(ast.parse(text)) if not ast.get_docstring(n)]


def fill(text: str, core) -> tuple[str, list[str]]:
    """The stub with every missing docstring copied from the runtime; the names still missing
    (no runtime docstring either)."""
    lines = text.split("\n")
    left = []
    # Bottom to top, so that earlier positions stay valid.
    for qual, node in sorted(missing(text), key=lambda qn: -qn[1].lineno):
        doc = runtime_doc(core, qual)
        if doc is None:
            left.append(qual)
            continue
        body = node.body[0]
        is_ellipsis = isinstance(body, ast.Expr) and isinstance(body.value, ast.Constant) \
            and body.value.value is Ellipsis
        if not (is_ellipsis and body.lineno == body.end_lineno):
            left.append(qual)
            continue
        indent = " " * (node.col_offset + 4)
        doc = doc.replace("\\", "\\\\").replace('"""', '\\"\\"\\"')
        block = textwrap.indent(f'"""{doc}"""', indent).split("\n")
        row = body.lineno - 1
        line = lines[row]
        head = line[: body.col_offset].rstrip()
        tail = line[body.end_col_offset:]
        lines[row : row + 1] = [head] + block + ([tail] if tail.strip() else [])
    return "\n".join(lines), sorted(left)


def strip(text: str, names: list[str]) -> str:
    """The stub with the docstrings of ``names`` (qualnames) replaced by ``...``."""
    lines = text.split("\n")
    nodes = [(q, n) for q, n in targets(ast.parse(text)) if q in names and ast.get_docstring(n)]
    unknown = set(names) - {q for q, _ in nodes}
    if unknown:
        raise SystemExit(f"no documented stub item named {sorted(unknown)}")
    for _, node in sorted(nodes, key=lambda qn: -qn[1].lineno):
        doc = node.body[0]
        first, last = doc.lineno - 1, doc.end_lineno - 1
        if isinstance(node, ast.FunctionDef) and len(node.body) == 1:
            sig_end = first - 1
            lines[sig_end] = lines[sig_end] + " ..."
            del lines[first : last + 1]
        else:
            raise SystemExit(f"{node.name}: only a def whose body is its docstring can be refreshed")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--write", action="store_true", help="fill the stub's missing docstrings")
    ap.add_argument("--check", action="store_true", help="fail if any docstring is missing")
    ap.add_argument("--refresh", nargs="+", default=[], metavar="NAME",
                    help="recopy these items' docstrings from the runtime (implies --write)")
    args = ap.parse_args(argv)
    text = STUB.read_text()
    if args.refresh:
        text = strip(text, args.refresh)
    if args.write or args.refresh:
        import coopdmp._core as core

        text, left = fill(text, core)
        STUB.write_text(text)
        for q in left:
            print(f"no docstring at runtime either: {q}", file=sys.stderr)
    gaps = [q for q, _ in missing(text)]
    for q in gaps:
        print(f"{STUB.name}: {q} has no docstring", file=sys.stderr)
    return 1 if (args.check and gaps) else 0


if __name__ == "__main__":
    sys.exit(main())
