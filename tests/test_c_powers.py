"""Half-integer powers in the C printer: x**(k/2) is sqrt(x) times a small power, not pow().

The bicycle's front contact has a root s = √(1 − (n·a)²) whose powers −1/2 and −3/2 were two
pow() calls per rhs. The printed text must evaluate, in C, to the power itself.
"""

from __future__ import annotations

import math
import shutil
import subprocess
from pathlib import Path

import pytest
import sympy

from eomgen.emit.printing import SCALARS, CPrinter

X = sympy.Symbol("x")
ODD = list(range(-11, 12, 2))  # 1/2 is SymPy's own sqrt(); |k| > 9 keeps pow()


def test_half_integer_powers_use_sqrt_and_keep_their_value(tmp_path: Path) -> None:
    if shutil.which("cc") is None:
        pytest.skip("no C compiler")
    printer = CPrinter({X: "x"})
    texts = {k: printer.doprint((X + 1) ** sympy.Rational(k, 2)) for k in ODD}
    for k, text in texts.items():
        assert ("pow(" in text) == (abs(k) > 9), (k, text)
    lines = "\n".join(f'    printf("%.17g\\n", {text});' for text in texts.values())
    source = tmp_path / "powers.c"
    source.write_text(
        "#include <math.h>\n#include <stdio.h>\n#include <stdlib.h>\n"
        f"int main(int argc, char **argv) {{\n    double x = atof(argv[1]);\n{lines}\n"
        "    return 0;\n}\n",
        encoding="utf-8",
    )
    exe = tmp_path / "powers"
    subprocess.run(["cc", "-O2", "-std=c99", str(source), "-o", str(exe), "-lm"], check=True)
    for x in (0.3, 0.7, 2.5):
        out = subprocess.run([str(exe), repr(x)], check=True, capture_output=True, text=True)
        for k, value in zip(ODD, map(float, out.stdout.split())):
            exact = (x + 1) ** (k / 2)
            assert math.isclose(value, exact, rel_tol=8 * 2.0**-52), (k, x, value, exact)


def test_float_scalar_uses_sqrtf() -> None:
    text = CPrinter({X: "x"}, SCALARS["float"]).doprint(X ** sympy.Rational(-3, 2))
    assert text == "(1.0f/(sqrtf(x)*x))"
