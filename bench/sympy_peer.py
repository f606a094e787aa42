#!/usr/bin/env python3
"""The peer comparison of issue 5: the 6-DOF quadrotor's exact law derived and CSE'd by SymPy,
timed against `hofa derive` in the same run, interleaved, on the same machine.

SymPy does what hofa does (docs/design.md §2): the leftover law alpha for (F, tau_psi) on the rows
z, psi; its derivatives along the closed loop; x'''' and y'''' with the loop closed; Gamma
(the u_z2 coefficient) and the right-hand side v1 - A z1^(0~3) - Phi; then `cse` over alpha,
Gamma and the right-hand side together, and `count_ops` of the result.

Both run as processes, alternately, and the medians are compared.
Usage: bench/sympy_peer.py [HOFA_BINARY] [--repetitions N]
"""
import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

import sympy as sp

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SPEC = os.path.join(ROOT, "models", "quadrotor_6dof.yaml")


def derive_with_sympy():
    """Returns (operation count after cse, wall seconds)."""
    start = time.perf_counter()
    names = ["x", "y", "z", "phi", "theta", "psi"]
    q = [sp.Symbol(n) for n in names]
    dq = [sp.Symbol(n + "'") for n in names]
    m, g, kx, ky, kz, Ix, Iy, Iz = sp.symbols("m g kx ky kz Ix Iy Iz")
    F, tau_phi, tau_theta, tau_psi = sp.symbols("F tau_phi tau_theta tau_psi")
    x, y, z, phi, theta, psi = q
    dx, dy, dz, dphi, dtheta, dpsi = dq
    c, s = sp.cos, sp.sin
    acc = [  # q'' = f + B u
        -(kx / m) * dx + (c(phi) * s(theta) * c(psi) + s(phi) * s(psi)) * F / m,
        -(ky / m) * dy + (c(phi) * s(theta) * s(psi) - s(phi) * c(psi)) * F / m,
        -(kz / m) * dz + c(phi) * c(theta) * F / m - g,
        ((Iy - Iz) / Ix) * dtheta * dpsi + tau_phi / Ix,
        ((Iz - Ix) / Iy) * dphi * dpsi + tau_theta / Iy,
        ((Ix - Iy) / Iz) * dphi * dtheta + tau_psi / Iz,
    ]
    # Design: per output a_0..a_{d-1} and numerator b_0..b_p, reference jets r^(k).
    def loop(name, degree, numerator):
        a = sp.symbols(f"a_{name}_0:{degree}")
        b = sp.symbols(f"b_{name}_0:{numerator}")
        r = sp.symbols(f"{name}_ref_0:{numerator + 3}")
        return a, b, r
    ax, bx, rx = loop("x", 4, 5)
    ay, by, ry = loop("y", 4, 5)
    az, bz, rz = loop("z", 2, 3)
    apsi, bpsi, rpsi = loop("psi", 2, 3)

    # Leftover law: [z'', psi''] = f2y + L [F, tau_psi]  =>  alpha = L^-1 (v2 - A y2 - f2y)
    uz1 = [F, tau_psi]
    rows = [acc[2], acc[5]]
    L = sp.Matrix([[sp.diff(r, u) for u in uz1] for r in rows])
    f2y = sp.Matrix([r.subs({F: 0, tau_psi: 0}) for r in rows])
    v2 = sp.Matrix([sum(bz[k] * rz[k] for k in range(3)) - az[0] * z - az[1] * dz,
                    sum(bpsi[k] * rpsi[k] for k in range(3)) - apsi[0] * psi - apsi[1] * dpsi])
    alpha = L.LUsolve(v2 - f2y)
    alpha = [sp.simplify(a) for a in alpha]

    # Total derivative along the closed loop (u_z1 = alpha, u_z2 symbols kept).
    closed = [e.subs({F: alpha[0], tau_psi: alpha[1]}) for e in acc]
    refs = [(rz, 3), (rpsi, 3), (rx, 5), (ry, 5)]

    def D(e):
        out = 0
        for i in range(6):
            out += sp.diff(e, q[i]) * dq[i] + sp.diff(e, dq[i]) * closed[i]
        for r, n in refs:
            for k in range(n + 2):
                out += sp.diff(e, r[k]) * r[k + 1]
        return out

    exact = [alpha[0], alpha[1]]
    gamma, rhs = [], []
    for row, (a, b, r) in zip(range(2), [(ax, bx, rx), (ay, by, ry)]):
        j0 = q[row]
        j1 = dq[row]
        j2 = closed[row]
        j3 = D(j2)
        j4 = sp.expand(D(j3))
        coefficients = [sp.diff(j4, u) for u in (tau_phi, tau_theta)]
        phi_part = j4.subs({tau_phi: 0, tau_theta: 0})
        v1 = sum(b[k] * r[k] for k in range(5))
        gamma += coefficients
        rhs.append(v1 - a[0] * j0 - a[1] * j1 - a[2] * j2 - a[3] * j3 - phi_part)
    replacements, reduced = sp.cse(exact + gamma + rhs)
    operations = sum(sp.count_ops(e) for _, e in replacements) + sum(sp.count_ops(e) for e in reduced)
    return operations, time.perf_counter() - start


def derive_with_sympy_process():
    """The SymPy derivation as its own process, like `hofa derive`: (operations, wall seconds)."""
    start = time.perf_counter()
    result = subprocess.run([sys.executable, os.path.abspath(__file__), "--sympy-only"], check=True,
                            capture_output=True, text=True)
    return int(result.stdout.split()[0]), time.perf_counter() - start


def derive_with_hofa(binary, out):
    start = time.perf_counter()
    subprocess.run([binary, "derive", SPEC, "-o", out], check=True, stdout=subprocess.DEVNULL)
    elapsed = time.perf_counter() - start
    header = open(os.path.join(out, "quadrotor_6dof", "quadrotor_6dof.h")).read()
    operations = int(re.search(r"// operations: (\d+)\ninline Input exact_law", header).group(1))
    return operations, elapsed


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("hofa", nargs="?", default=os.path.join(ROOT, "build", "derive", "hofa"))
    parser.add_argument("--repetitions", type=int, default=3)
    parser.add_argument("--sympy-only", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.sympy_only:
        print(derive_with_sympy()[0])
        return
    hofa_times, sympy_times = [], []
    with tempfile.TemporaryDirectory() as out:
        for _ in range(args.repetitions):  # interleaved
            hofa_ops, t = derive_with_hofa(args.hofa, out)
            hofa_times.append(t)
            sympy_ops, t = derive_with_sympy_process()
            sympy_times.append(t)
    h, s = statistics.median(hofa_times), statistics.median(sympy_times)
    print(f"sympy {sp.__version__}, python {sys.version.split()[0]}, {args.repetitions} interleaved repetitions")
    print(f"6-DOF derivation + CSE, process wall time (median): hofa derive {h:.3f} s, SymPy {s:.3f} s, "
          f"ratio {s / h:.1f}x")
    print(f"6-DOF exact law, operations after CSE: hofa {hofa_ops}, SymPy cse+count_ops {sympy_ops}, "
          f"ratio {hofa_ops / sympy_ops:.2f}")


if __name__ == "__main__":
    main()
