"""Read the shared JSON of `poincare dynamics MODEL --emit json` (docs/shared-format.md).

    import read_shared
    eqs = read_shared.load("pendulum.json")        # SymPy objects
    eqs["M"], eqs["F"], eqs["q"]                     # Matrix, Matrix (column), [Symbol, ...]
    read_shared.evaluate("pendulum.json", {"theta1": 0.3, ...})   # floats, no trees built

From a shell, `python3 read_shared.py DOC.json name=value ...` prints the numbers of
`evaluate` as JSON (the document may also come on stdin as `-`).

`load` rebuilds every intermediate in order with `parse_expr`, each definition read with
the earlier names bound to what they stand for, so the expressions share their
subexpressions in memory as they do in the document; `load(..., keep_names=True)` leaves the
names as symbols instead and returns the definitions under "intermediates".
`evaluate` substitutes floats name by name: every definition becomes a number before the next
one is read, so its cost is the document's length however large the printed trees would be.
"""

import json
import keyword
import os
import re
import sys

import sympy
from sympy.parsing.sympy_parser import convert_xor, parse_expr, standard_transformations

TRANSFORMATIONS = standard_transformations + (convert_xor,)

# parse_expr's default namespace, built once instead of at every call.
_GLOBALS = {}
exec("from sympy import *", _GLOBALS)

# The plain syntax's functions and constants (crates/cas/src/print/plain.rs).
BUILTINS = {name: getattr(sympy, name) for name in (
    "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "exp", "log", "sqrt",
    "sinh", "cosh", "tanh", "sign", "Derivative", "Subs")}
BUILTINS.update({"abs": sympy.Abs, "pi": sympy.pi, "E": sympy.E, "inf": sympy.oo, "nan": sympy.nan})

# Names of the document (a letter or underscore first); not the exponent of `1.5e-7`.
_NAME = re.compile(r"(?<![\w.])[A-Za-z_]\w*")

# Which fields hold what.
_LISTS = ("parameters", "q", "p")
_MATRICES = ("V", "M", "C")
_VECTORS = ("Cp", "F", "Q")
_PER_JOINT = ("X", "H")


def read(path_or_text):
    """The document as JSON data: from a path, from JSON text, or a dict passed through."""
    if isinstance(path_or_text, dict):
        return path_or_text
    if isinstance(path_or_text, (str, bytes)) and path_or_text.lstrip()[:1] in ("{", b"{"):
        return json.loads(path_or_text)
    with open(os.fspath(path_or_text)) as f:
        return json.load(f)


def _parse(text, env):
    """`text` read by SymPy with the document's names taken from `env`.

    Names not yet in `env` become symbols (or undefined functions before `(`); a name that
    is a Python keyword (`lambda`) is renamed for the parser and keeps its own name.
    """
    local = {}
    for m in _NAME.finditer(text):
        name = m.group()
        if name in env or name in BUILTINS:
            continue
        call = text[m.end():].lstrip().startswith("(")
        env[name] = sympy.Function(name) if call else sympy.Symbol(name)
    for name in set(_NAME.findall(text)):
        value = env.get(name, BUILTINS.get(name))
        if keyword.iskeyword(name):
            alias = name + "__kw"
            text = re.sub(r"(?<![\w.])" + name + r"\b", alias, text)
            local[alias] = value
        else:
            local[name] = value
    return parse_expr(text, local_dict=local, global_dict=_GLOBALS, transformations=TRANSFORMATIONS)


def _symbols(doc):
    """The model's own symbols (q, p, parameters), so that names SymPy knows (`Q`, `S`, `N`) stay symbols."""
    return {name: sympy.Symbol(name) for field in _LISTS for name in doc.get(field, [])}


def _convert(doc, read_one):
    out = {}
    for field in _MATRICES:
        if field in doc:
            out[field] = sympy.Matrix([[read_one(e) for e in row] for row in doc[field]])
    for field in _VECTORS:
        if field in doc:
            out[field] = sympy.Matrix([read_one(e) for e in doc[field]])
    for field in _PER_JOINT:
        if field in doc:
            out[field] = {int(k): sympy.Matrix([[read_one(e) for e in row] for row in m])
                          for k, m in doc[field].items()}
    if "V_blocks" in doc:
        out["V_blocks"] = [sympy.Matrix([[read_one(e) for e in row] for row in m]) for m in doc["V_blocks"]]
    return out


def load(path_or_text, keep_names=False):
    """The equations as SymPy objects: "q", "p", "parameters" (lists of symbols), "V", "M",
    "C" (matrices), "Cp", "F", "Q" (column matrices), "X", "H" ({joint number: matrix}),
    "V_blocks" (list of matrices) and "intermediates" ({name: definition}).

    With `keep_names=False` the names are replaced by what they stand for and the
    definitions in "intermediates" are over the model's symbols; with `keep_names=True`
    they stay symbols and each definition is over earlier names (e.g. for `sympy.cse`-style
    code generation of a large model).
    """
    doc = read(path_or_text)
    env = _symbols(doc)
    intermediates = {}
    for name, definition in doc.get("intermediates", []):
        value = _parse(definition, env)
        intermediates[name] = value
        env[name] = sympy.Symbol(name) if keep_names else value
    out = _convert(doc, lambda e: _parse(e, env))
    for field in _LISTS:
        out[field] = [env[name] for name in doc.get(field, [])]
    out["intermediates"] = intermediates
    return out


def evaluate(path_or_text, values):
    """The document's matrices as floats at `values` ({symbol name: number}, which must give
    every symbol the document uses): {"M": rows, "Cp": [...], "F": [...], "Q": [...], ...}."""
    doc = read(path_or_text)
    env = {name: sympy.Float(v) for name, v in values.items()}

    def number(text):
        before = set(env)
        v = _parse(text, env)
        unknown = sorted(set(env) - before)
        if unknown:
            raise KeyError("no value for " + ", ".join(unknown))
        return v

    for name, definition in doc.get("intermediates", []):
        env[name] = number(definition)
    out = {}
    for field, m in _convert(doc, number).items():
        if isinstance(m, dict):
            out[field] = {k: _floats(v) for k, v in m.items()}
        elif isinstance(m, list):
            out[field] = [_floats(v) for v in m]
        else:
            out[field] = _floats(m)
    for field in _VECTORS:
        if field in out:
            out[field] = [row[0] for row in out[field]]
    return out


def _floats(m):
    return [[float(x) for x in m.row(i)] for i in range(m.rows)]


def main(argv):
    if len(argv) < 2:
        sys.exit("usage: read_shared.py DOC.json|- name=value ...")
    source = sys.stdin.read() if argv[1] == "-" else argv[1]
    values = {}
    for item in argv[2:]:
        name, _, value = item.partition("=")
        values[name.strip()] = float(value)
    try:
        print(json.dumps(evaluate(source, values)))
    except KeyError as e:
        sys.exit("read_shared.py: " + e.args[0])


if __name__ == "__main__":
    main(sys.argv)
