"""Operation counts of the W-polynomial coefficients: the structured derivation the code is
generated from, against the seed's route (Appendix A: expand into monomials of the pose),
both after one canonical CSE. Part of `make bench`."""
import sympy as sp

from gantrytau.codegen.expressions import count_ops
from gantrytau.derive import w_polynomial
from gantrytau.model.geometry import load_geometry


def after_cse(expressions) -> int:
    temporaries, reduced = sp.cse(expressions, order="canonical")
    return sum(count_ops(e) for _, e in temporaries) + sum(count_ops(e) for e in reduced)


def main() -> None:
    structured = w_polynomial.w_poly_coefficients(load_geometry())
    expanded = [sp.expand(c) for c in structured]
    monomials = sum(len(sp.Add.make_args(c)) for c in expanded)
    print(f"W polynomial c0..c8, structured: {after_cse(structured)} ops after CSE")
    print(f"W polynomial c0..c8, expanded into {monomials} monomials: {after_cse(expanded)} ops after CSE")


if __name__ == "__main__":
    main()
