#!/usr/bin/env python3
"""Derives the bitsliced AES S-box circuit of firmware/secoc/aes128.cpp and prints it as C++.

The S-box is inversion in GF(2^8) followed by the affine map of FIPS-197. The inversion is done
in the tower GF(((2^2)^2)^2):  GF(4) = GF(2)[W]/(W^2+W+1),  GF(16) = GF(4)[Z]/(Z^2+Z+N),
GF(256) = GF(16)[Y]/(Y^2+Y+nu), polynomial bases at every level. For every admissible (N, nu)
and every root of the AES polynomial in the tower (which fixes the basis change), the script
builds the circuit: a top linear layer (the basis change and every linear form the first
multiplication needs), the GF(16) inversion in the middle, a bottom linear layer (the products
back to the polynomial basis, with the affine matrix). The linear layers are reduced with Paar's
greedy common-pair heuristic; the choice with the fewest XORs is printed. The circuit is checked
on all 256 inputs against the S-box computed from its definition. Python 3 standard library.

`aes_sbox.py --check FILE` instead runs the straight-line `sub_bytes` of FILE (the circuit the
firmware uses, firmware/secoc/aes128.cpp) on all 256 inputs and fails unless it gives S(x) + 0x63.
"""
import re
import sys


def gmul(a, b):  # GF(2^8) of FIPS-197
    r = 0
    for i in range(8):
        if b >> i & 1:
            r ^= a << i
    for i in range(15, 7, -1):
        if r >> i & 1:
            r ^= 0x11B << (i - 8)
    return r


def ginv(a):
    return 0 if a == 0 else next(y for y in range(1, 256) if gmul(a, y) == 1)


def sbox(a):
    x, s = ginv(a), 0x63
    for i in range(8):
        bit = (x >> i) ^ (x >> ((i + 4) % 8)) ^ (x >> ((i + 5) % 8)) ^ (x >> ((i + 6) % 8)) ^ (
            x >> ((i + 7) % 8))
        s ^= (bit & 1) << i
    return s


SBOX = [sbox(a) for a in range(256)]
assert SBOX[0x00] == 0x63 and SBOX[0x01] == 0x7C and SBOX[0x53] == 0xED


def m4(a, b):  # GF(4): a0 + a1 W
    a0, a1, b0, b1 = a & 1, a >> 1, b & 1, b >> 1
    return ((a1 & b1) ^ (a0 & b0)) | (((a1 & b1) ^ (a1 & b0) ^ (a0 & b1)) << 1)


def m16(a, b, n):  # GF(16): lo + hi Z, Z^2 = Z + N
    al, ah, bl, bh = a & 3, a >> 2, b & 3, b >> 2
    hh = m4(ah, bh)
    return (m4(hh, n) ^ m4(al, bl)) | ((hh ^ m4(ah, bl) ^ m4(al, bh)) << 2)


def m256(a, b, n, nu):  # GF(256): lo + hi Y, Y^2 = Y + nu
    al, ah, bl, bh = a & 15, a >> 4, b & 15, b >> 4
    hh = m16(ah, bh, n)
    return (m16(hh, nu, n) ^ m16(al, bl, n)) | ((hh ^ m16(ah, bl, n) ^ m16(al, bh, n)) << 4)


def rows_of(f, nin, nout):  # the GF(2) matrix of a linear map, row j = the inputs of output j
    return [sum(1 << i for i in range(nin) if f(1 << i) >> j & 1) for j in range(nout)]


def forms9(x):  # the AND operands of a GF(16) Karatsuba product, x = (lo.lo, lo.hi, hi.lo, hi.hi)
    l0, l1, h0, h1 = x
    s0, s1 = l0 ^ h0, l1 ^ h1
    return [h0, h1, h0 ^ h1, l0, l1, l0 ^ l1, s0, s1, s0 ^ s1]


def paar(targets, nin):
    """XOR program computing each target (a bit mask over nin inputs): [(new, a, b)], outputs."""
    sets = [set(i for i in range(nin) if t >> i & 1) for t in targets]
    ops, n = [], nin
    while True:
        count = {}
        for s in sets:
            ss = sorted(s)
            for i in range(len(ss)):
                for j in range(i + 1, len(ss)):
                    count[(ss[i], ss[j])] = count.get((ss[i], ss[j]), 0) + 1
        if not count:
            break
        (a, b), _ = max(count.items(), key=lambda kv: (kv[1], -kv[0][0], -kv[0][1]))
        ops.append((n, a, b))
        for s in sets:
            if a in s and b in s:
                s -= {a, b}
                s.add(n)
        n += 1
    return ops, [next(iter(s)) if s else None for s in sets]


def build(n, nu, cols):
    def to_tower(a):
        return 0 if a == 0 else __import__('functools').reduce(
            lambda r, i: r ^ (cols[i] if a >> i & 1 else 0), range(8), 0)
    back = [0] * 256
    for a in range(256):
        back[to_tower(a)] = a
    rin = rows_of(to_tower, 8, 8)
    rout = rows_of(lambda x: SBOX[ginv(back[x])] ^ 0x63, 8, 8)
    sq = lambda x: m16(x, x, n)
    dlin_rows = rows_of(lambda t: m16(nu, sq(t >> 4), n) ^ sq(t & 15), 8, 4)
    lo, hi = rin[0:4], rin[4:8]
    hl = [lo[i] ^ hi[i] for i in range(4)]
    dlin = [0] * 4
    for j in range(4):
        for i in range(8):
            if dlin_rows[j] >> i & 1:
                dlin[j] ^= rin[i]
    top = sorted(set(forms9(hi) + forms9(lo) + forms9(hl) + dlin))
    top_ops, top_out = paar(top, 8)
    res = [0b011 | 0b100 << 0, 0, 0, 0]
    # A GF(16) product from its 9 ANDs p0..p8 (forms9 order): mul(x, y) = (p00^p11, p00^ps) for
    # m1 = (p0, p1, p2), m2 = (p3, p4, p5), m3 = (p6, p7, p8); lo = N m1 + m2, hi = m3 + m2.
    def mul_res(a, b, c):
        return (1 << a | 1 << b, 1 << a | 1 << c)
    m1, m2, m3 = mul_res(0, 1, 2), mul_res(3, 4, 5), mul_res(6, 7, 8)
    nm1 = (m1[0] ^ m1[1], m1[0]) if n == 3 else (m1[1], m1[0] ^ m1[1])  # N = W+1 or N = W
    res = [nm1[0] ^ m2[0], nm1[1] ^ m2[1], m3[0] ^ m2[0], m3[1] ^ m2[1]]
    r8 = res + [x << 9 for x in res]
    outs = [0] * 8
    for j in range(8):
        for i in range(8):
            if rout[j] >> i & 1:
                outs[j] ^= r8[i]
    bot_ops, bot_out = paar(outs, 18)
    return dict(n=n, nu=nu, rin=rin, rout=rout, top=top, top_ops=top_ops, top_out=top_out,
                hi=hi, lo=lo, hl=hl, dlin=dlin, res=res, outs=outs, bot_ops=bot_ops,
                bot_out=bot_out)


def candidates():
    for n in (2, 3):
        if any(m4(z, z) ^ z ^ n == 0 for z in range(4)):
            continue
        for nu in range(1, 16):
            if any(m16(y, y, n) ^ y ^ nu == 0 for y in range(16)):
                continue
            for g in range(256):
                p = [1]
                for _ in range(8):
                    p.append(m256(p[-1], g, n, nu))
                if p[8] ^ p[4] ^ p[3] ^ p[1] ^ p[0] == 0:
                    yield build(n, nu, p[:8])


def emit(c):
    """C++ statements over s[0..7] (in) -> s[0..7] (out), and the circuit's gate counts."""
    lines, names = [], {}
    for i in range(8):
        names[i] = f"x{i}"
    lines.append("  const uint32_t " + ", ".join(f"x{i} = s[{i}]" for i in range(8)) + ";")
    xors = ands = 0
    for (k, a, b) in c["top_ops"]:
        names[k] = f"t{k - 8}"
        lines.append(f"  const uint32_t t{k - 8} = {names[a]} ^ {names[b]};")
        xors += 1
    form = {f: names[c["top_out"][i]] for i, f in enumerate(c["top"])}
    H, L, S = [[form[f] for f in forms9(v)] for v in (c["hi"], c["lo"], c["hl"])]
    D = [form[f] for f in c["dlin"]]
    lines.append("  // d = nu hi^2 + lo^2 + hi lo")
    for k in range(9):
        lines.append(f"  const uint32_t a{k} = {H[k]} & {L[k]};")
        ands += 1
    names_p = [f"a{k}" for k in range(9)]
    def combo(mask, nm):
        terms = [nm[i] for i in range(len(nm)) if mask >> i & 1]
        return " ^ ".join(terms), len(terms) - 1
    for j in range(4):
        e, x = combo(c["res"][j], names_p)
        lines.append(f"  const uint32_t d{j} = {D[j]} ^ {e};")
        xors += x + 1
    lines.append("  // e = d^-1 in GF(16)")
    if c["n"] == 3:  # N = W + 1: N (a0 + a1 W)^2 = a0 + (a0 + a1) W
        f_lin = ("d0 ^ d1 ^ d2", "d1 ^ d2 ^ d3")
    else:  # N = W: N (a0 + a1 W)^2 = a1 + a0 W ... computed generically below
        f_lin = None
    # Generic: f = N dh^2 + dl^2 + dh dl, from the GF(16) arithmetic (linear part as a matrix).
    n = c["n"]
    def lin_f(d):
        dl, dh = d & 3, d >> 2
        return m4(n, m4(dh, dh)) ^ m4(dl, dl)
    fr = rows_of(lin_f, 4, 2)
    dn = ["d0", "d1", "d2", "d3"]
    lines.append("  const uint32_t b0 = d2 & d0, b1 = d3 & d1, b2 = (d2 ^ d3) & (d0 ^ d1);")
    ands += 3
    xors += 2
    for j, (extra) in enumerate(("b0 ^ b1", "b0 ^ b2")):
        e, x = combo(fr[j], dn)
        lines.append(f"  const uint32_t f{j} = {e} ^ {extra};")
        xors += x + 2
    # g = f^2 = (f0 ^ f1, f1); e_lo = (dh + dl) g, e_hi = dh g; g0 ^ g1 = f0
    lines.append("  const uint32_t g0 = f0 ^ f1;")
    xors += 1
    lines.append("  const uint32_t u0 = d0 ^ d2, u1 = d1 ^ d3;")
    xors += 2
    lines.append("  const uint32_t c0 = u0 & g0, c1 = u1 & f1, c2 = (u0 ^ u1) & f0;")
    lines.append("  const uint32_t c3 = d2 & g0, c4 = d3 & f1, c5 = (d2 ^ d3) & f0;")
    ands += 6
    xors += 1  # u0 ^ u1 (d2 ^ d3 is shared with b2)
    lines.append("  const uint32_t e0 = c0 ^ c1, e1 = c0 ^ c2, e2 = c3 ^ c4, e3 = c3 ^ c5;")
    xors += 4
    E = ["e2", "e3", "e2 ^ e3", "e0", "e1", "e0 ^ e1", "e0 ^ e2", "e1 ^ e3", "e0 ^ e1 ^ e2 ^ e3"]
    lines.append("  const uint32_t e02 = e0 ^ e2, e13 = e1 ^ e3;")
    E = ["e2", "e3", "(e2 ^ e3)", "e0", "e1", "(e0 ^ e1)", "e02", "e13", "(e02 ^ e13)"]
    xors += 2 + 3
    lines.append("  // the products (hi + lo) e and hi e")
    for k in range(9):
        lines.append(f"  const uint32_t p{k} = {S[k]} & {E[k]};")
    for k in range(9):
        lines.append(f"  const uint32_t p{k + 9} = {H[k]} & {E[k]};")
    ands += 18
    lines.append("  // back to the polynomial basis, with the affine matrix")
    bn = {i: f"p{i}" for i in range(18)}
    for (k, a, b) in c["bot_ops"]:
        bn[k] = f"q{k - 18}"
        lines.append(f"  const uint32_t q{k - 18} = {bn[a]} ^ {bn[b]};")
        xors += 1
    for j in range(8):
        lines.append(f"  s[{j}] = {bn[c['bot_out'][j]]};")
    return lines, xors, ands


def simulate(lines):
    """Runs the emitted statements on all 256 inputs at once (Python ints as 256-bit planes)."""
    env = {f"s": [sum(((a >> i) & 1) << a for a in range(256)) for i in range(8)]}
    code = "\n".join(l.strip().replace("const uint32_t ", "").replace(";", "") for l in lines
                     if not l.strip().startswith("//"))
    stmts = []
    for l in code.split("\n"):
        for part in l.split(", ") if not l.startswith("x0") else [l]:
            stmts.append(part)
    g = {"s": env["s"]}
    exec(code.replace("x0 = s[0], ", "x0 = s[0]\n").replace(", x", "\nx").replace(", b", "\nb")
         .replace(", c", "\nc").replace(", e", "\ne").replace(", u", "\nu"), g)
    out = g["s"]
    return all(sum(((out[i] >> a) & 1) << i for i in range(8)) == SBOX[a] ^ 0x63 for a in range(256))


def as_layers(lines, header):
    """The flat statements as three functions (each a screenful) and sub_bytes calling them: the
    linear forms t (top), the GF(16) inversion e of d (middle), the products and the way back to
    the polynomial basis (bottom). Names become array elements: xK -> s[K], tK -> t[K], eK -> e[K]."""
    def arrays(l):
        l = re.sub(r"\bx(\d)\b", r"s[\1]", l)
        l = re.sub(r"\bt(\d+)\b", r"t[\1]", l)
        return l
    top, mid, bot, part = [], [], [], None
    for l in lines[1:]:  # the first line copies s into x0..x7
        if part is None:
            part = top
        if l.strip() == "// d = nu hi^2 + lo^2 + hi lo":
            part = mid
        elif l.strip() == "// the products (hi + lo) e and hi e":
            part = bot
        part.append(l)
    out = []
    out.append("// The linear forms t every product needs, from the input planes s.")
    out.append(f"void sbox_forms(const uint32_t* s, uint32_t* t) {{")
    out += [arrays(l).replace("const uint32_t ", "") for l in top]
    out.append("}")
    out.append("")
    out.append("// e = d^-1 in GF(16), d = nu hi^2 + lo^2 + hi lo from the forms t and s.")
    out.append("void sbox_inverse(const uint32_t* s, const uint32_t* t, uint32_t* e) {")
    pairs = []  # e02, e13: the bottom layer's
    for l in mid[1:]:
        l = arrays(l)
        if l.strip().startswith("const uint32_t e02 = "):
            pairs.append(l)
            continue
        if l.strip().startswith("const uint32_t e0 = "):  # the result, one element a line
            out += ["  " + re.sub(r"^e(\d)", r"e[\1]", x.strip()) + ";"
                    for x in l.strip()[len("const uint32_t "):].rstrip(";").split(", ")]
            continue
        out.append(l)
    out.append("}")
    out.append("")
    out.append("// The products (hi + lo) e and hi e, and the way back to the polynomial basis with the")
    out.append("// affine matrix, into s.")
    out.append("void sbox_products(const uint32_t* t, const uint32_t* e, uint32_t* s) {")
    for l in pairs + bot[1:]:
        out.append(re.sub(r"\be(\d)\b", r"e[\1]", arrays(l)))
    out.append("}")
    out.append("")
    out.append("void sub_bytes(Planes s) {")
    out.append(header)
    out.append("  uint32_t t[37];")
    out.append("  uint32_t e[4];")
    out.append("  sbox_forms(s, t);")
    out.append("  sbox_inverse(s, t, e);")
    out.append("  sbox_products(t, e, s);")
    out.append("}")
    return out


def check_file(path):
    """Runs FILE's sub_bytes (one assignment a statement, planes s[0..7], bit i in plane i) on all
    256 inputs at once, Python ints as 256-bit planes; True when every byte gives S(x) + 0x63."""
    src = open(path, encoding="utf-8").read()
    m = re.search(r"void sub_bytes\(Planes s\) \{\n(.*?)\n\}\n", src, re.S)
    if m is None:
        sys.exit(f"aes_sbox.py: no sub_bytes(Planes s) in {path}")
    stmts = []
    for line in m.group(1).split("\n"):
        line = line.split("//")[0].strip()
        if not line:
            continue
        line = line.replace("const uint32_t ", "").rstrip(";")
        stmts += [part.strip() for part in line.split(", ")]
    g = {"s": [sum(((a >> i) & 1) << a for a in range(256)) for i in range(8)]}
    exec("\n".join(stmts), g)
    out = g["s"]
    return all(sum(((out[i] >> a) & 1) << i for i in range(8)) == SBOX[a] ^ 0x63 for a in range(256))


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--check":
        if not check_file(sys.argv[2]):
            sys.exit(f"aes_sbox.py: the sub_bytes of {sys.argv[2]} does not match the S-box")
        print(f"aes_sbox.py: the sub_bytes of {sys.argv[2]} gives S(x) + 0x63 on all 256 inputs")
        return
    best = None
    for c in candidates():
        cost = len(c["top_ops"]) + len(c["bot_ops"])
        if best is None or cost < best[0]:
            best = (cost, c)
    c = best[1]
    lines, xors, ands = emit(c)
    if not simulate(lines):
        sys.exit("aes_sbox.py: the circuit does not match the S-box")
    header = f"  // N = {c['n']}, nu = {c['nu']}: {xors} XOR + {ands} AND"
    print("\n".join(as_layers(lines, header)))


if __name__ == "__main__":
    main()
