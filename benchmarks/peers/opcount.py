"""Operation counts under one rule for every peer.

Counted: each binary addition or subtraction, each multiplication, each division, and one per sin or cos
evaluated. Not counted: negations, loads, stores, constants and copies. Anything else that is evaluated
(sqrt, pow with a non-integer exponent, ...) is counted under 'other' and shown separately.
"""

from collections import Counter


def _total(c):
    c["total"] = c["add"] + c["mul"] + c["div"] + c["trig"] + c["other"]
    return dict(c)


def sympy_ops(exprs):
    """Count the operations in sympy expressions the way sympy's C printer writes them (shared subexpressions
    are expected to have been named by cse already; a repeated subtree is counted each time it occurs)."""
    import sympy

    c = Counter(add=0, mul=0, div=0, trig=0, other=0)

    def power(e):
        """Multiplications in x**|e| written as a product."""
        return abs(int(e)) - 1

    def walk(e):
        if e.is_Atom:
            return
        if e.is_Add:
            c["add"] += len(e.args) - 1
            for a in e.args:
                walk(a)
        elif e.is_Mul:
            coeff, factors = e.as_coeff_mul()
            num, den = [], []
            for f in factors:
                if f.is_Pow and f.exp.is_Integer and f.exp < 0:
                    den.append(f)
                else:
                    num.append(f)
            if coeff != 1 and coeff != -1:
                num.append(coeff)
            if num:
                c["mul"] += len(num) - 1
            if den:
                c["div"] += 1
                c["mul"] += len(den) - 1
            for f in num:
                walk(f)
            for f in den:
                c["mul"] += power(f.exp)
                walk(f.base)
        elif e.is_Pow:
            if e.exp.is_Integer:
                c["mul"] += power(e.exp)
                if e.exp < 0:
                    c["div"] += 1
            else:
                c["other"] += 1
            walk(e.base)
        elif isinstance(e, (sympy.sin, sympy.cos)):
            c["trig"] += 1
            walk(e.args[0])
        else:
            c["other"] += 1
            for a in e.args:
                walk(a)

    for e in exprs:
        walk(e)
    return _total(c)


def casadi_ops(f):
    """Count the operations of an SX casadi.Function from its instruction list."""
    import casadi as ca

    c = Counter(add=0, mul=0, div=0, trig=0, other=0)
    kind = {
        ca.OP_ADD: "add", ca.OP_SUB: "add",
        ca.OP_MUL: "mul", ca.OP_SQ: "mul", ca.OP_TWICE: "mul",
        ca.OP_DIV: "div", ca.OP_INV: "div",
        ca.OP_SIN: "trig", ca.OP_COS: "trig",
    }
    free = {ca.OP_CONST, ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_PARAMETER, ca.OP_ASSIGN, ca.OP_NEG}
    others = Counter()
    for k in range(f.n_instructions()):
        op = f.instruction_id(k)
        if op in kind:
            c[kind[op]] += 1
        elif op not in free:
            c["other"] += 1
            others[op] += 1
    out = _total(c)
    if others:
        out["other_ops"] = {str(k): v for k, v in others.items()}
    return out
