"""Every generated numbers block of the docs equals what today's code produces (tests/regression/docs_numbers.py).

Text is compared exactly; numbers with a tolerance: relative 1e-3 in general (print precision), or one unit of the
quoted value's last printed digit when that is larger (a value on a rounding boundary, 62.65 %, prints as 62.6 or 62.7
depending on the last bits of a long saturated run, which differ between CPUs and BLAS builds), and
relative 5 % in the blocks and rows that quote Sec. IV runs of the printed law, which is unstable
(+0.41 1/s) and amplifies round-off differences between library builds (as test_section_iv_golden.py), and in the
full-plant ablation block: its runs are the laws of model (6) on the full NPS AUV II with saturated fins and shaft
(limit cycles, fins at their limit 85-100 % of the time), which amplify round-off too (the same code on two CPUs,
session 6: final position error 1.44 vs 1.41 m, time at the stern limit 86.2 vs 86.0 %).
On a mismatch, regenerate with ``python tests/regression/docs_numbers.py --write`` after checking why.
"""

import re
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
import docs_numbers as D

_NUM = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def _split(text):
    return _NUM.sub("#", text), [float(x) for x in _NUM.findall(text)]


def _last_digit(number: str) -> float:
    """One unit of the last printed digit of ``number`` ("62.7" -> 0.1, "156" -> 1, "-8.676e4" -> 10)."""
    mantissa, _, exponent = number.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 10.0 ** (int(exponent or 0) - decimals)


def _compare(quoted: str, now: str, where: str, loose_block: bool = False):
    ql, nl = quoted.splitlines(), now.splitlines()
    assert len(ql) == len(nl), f"{where}: {len(ql)} lines quoted, {len(nl)} generated"
    for a, b in zip(ql, nl):
        ta, va = _split(a)
        tb, vb = _split(b)
        assert ta == tb, f"{where}: text differs:\n  docs: {a}\n  now:  {b}"
        loose = loose_block or "printed:" in b
        for x, y, digits in zip(va, vb, _NUM.findall(a)):
            tol = max((5e-2 if loose else 1e-3) * abs(y), _last_digit(digits)) + 1e-12
            assert abs(x - y) <= tol, f"{where}: {x} quoted, {y} now:\n  docs: {a}\n  now:  {b}"


def test_number_pattern_splits_text_from_values():
    assert _split("| -8.676e4 N | 0.47 m / 0.83 mm |") == ("| # N | # m / # mm |", [-8.676e4, 0.47, 0.83])


def test_last_printed_digit():
    assert [_last_digit(x) for x in ("62.7", "156", "-8.676e4", "0.0473", "1e-5")] == pytest.approx(
        [0.1, 1.0, 10.0, 1e-4, 1e-5]
    )
    # one digit's flip passes, two do not
    _compare("| 87.9 % / 62.7 % |", "| 87.9 % / 62.6 % |", "t")
    with pytest.raises(AssertionError):
        _compare("| 87.9 % / 62.7 % |", "| 87.9 % / 62.5 % |", "t")


@pytest.mark.slow
@pytest.mark.parametrize("name", list(D.BLOCKS))
def test_docs_quote_what_the_code_computes(name):
    now = D.BLOCKS[name][0]()
    for path in D.BLOCKS[name][1]:
        _compare(D.quoted(name, path), now, f"{path} block {name}", loose_block=name in ("section-iv", "full-plant"))
