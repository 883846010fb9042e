"""addon/a2b_blender/_a2b.pyi held to the built module: every public name of
_a2b is in the stub and every name of the stub in _a2b; functions and methods
take the same parameters, in the same order, with the same defaults, as the
signature line pybind11 writes into each docstring; the exceptions derive
from the same built-in errors."""
import ast
import builtins

import pytest

from a2b_paths import ROOT

STUB = ROOT / "addon" / "a2b_blender" / "_a2b.pyi"


def stub_tree():
    """{name: ast node} of the stub's top level."""
    names = {}
    for node in ast.parse(STUB.read_text()).body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names[node.name] = node
        elif isinstance(node, ast.AnnAssign):
            names[node.target.id] = node
    return names


def public(names):
    return {n for n in names if not n.startswith("_") or n in ("__version__",)}


def split_top_level(text):
    """Splits 'a: Dict[str, int], b: int = 1' at the commas outside brackets."""
    parts, depth, start = [], 0, 0
    for i, c in enumerate(text):
        depth += c in "[(" and 1 or (c in "])" and -1 or 0)
        if c == "," and depth == 0:
            parts.append(text[start:i].strip())
            start = i + 1
    if text[start:].strip():
        parts.append(text[start:].strip())
    return parts


def pybind_parameters(function):
    """[(name, default or None)] from pybind11's first docstring line
    'name(a: T, b: T = v) -> R' (without `self`)."""
    line = function.__doc__.splitlines()[0]
    inside = line[line.index("(") + 1:line.rindex(") ->")]
    out = []
    for part in split_top_level(inside):
        name, _, rest = part.partition(":")
        default = rest.split(" = ", 1)[1] if " = " in rest else None
        if name.strip() != "self":
            out.append((name.strip(), default))
    return out


def stub_parameters(node):
    """[(name, default or None)] of a stub function (without `self`); defaults as Python source."""
    args = node.args.args
    defaults = [None] * (len(args) - len(node.args.defaults)) + [ast.unparse(d) for d in node.args.defaults]
    return [(a.arg, d) for a, d in zip(args, defaults) if a.arg != "self"]


def same_default(stub, built):
    if stub is None or built is None:
        return stub is built
    try:
        return ast.literal_eval(stub) == ast.literal_eval(built)
    except ValueError:
        return stub == built


def check_signature(what, node, function):
    stub, built = stub_parameters(node), pybind_parameters(function)
    assert [n for n, _ in stub] == [n for n, _ in built], f"{what}: stub {stub} but _a2b {built}"
    for (name, s), (_, b) in zip(stub, built):
        assert same_default(s, b), f"{what}({name}): default {s} in the stub, {b} in _a2b"


def test_every_public_name_is_in_the_stub_and_back(a2b_module):
    stub, built = public(stub_tree()), public(dir(a2b_module))
    assert built - stub == set(), f"in _a2b but not in {STUB.name}: {sorted(built - stub)}"
    assert stub - built == set(), f"in {STUB.name} but not in _a2b: {sorted(stub - built)}"


@pytest.mark.parametrize("name", sorted(n for n, node in stub_tree().items() if isinstance(node, ast.FunctionDef)))
def test_function_signatures(a2b_module, name):
    check_signature(name, stub_tree()[name], getattr(a2b_module, name))


def test_classes_and_exceptions(a2b_module):
    for name, node in stub_tree().items():
        if not isinstance(node, ast.ClassDef):
            continue
        built = getattr(a2b_module, name)
        bases = [ast.unparse(b) for b in node.bases]
        if bases:  # an exception: the same built-in base
            assert all(issubclass(built, getattr(builtins, b)) for b in bases), (name, bases)
            continue
        members = {m.name: m for m in node.body if isinstance(m, ast.FunctionDef)}
        stub, have = public(members), public(dir(built))
        assert stub == have, f"{name}: stub {sorted(stub)} but _a2b {sorted(have)}"
        for member, m in members.items():
            if any(ast.unparse(d) == "property" for d in m.decorator_list):
                assert isinstance(getattr(built, member), property), f"{name}.{member} is not a property in _a2b"
            else:
                check_signature(f"{name}.{member}", m, getattr(built, member))
