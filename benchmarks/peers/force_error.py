#!/usr/bin/env python3
"""RMS force error of LAMMPS dumps (id fx fy fz) against a reference dump:
sqrt(sum_i |F_i - F_ref,i|^2 / sum_i |F_ref,i|^2).

    force_error.py reference.dump test.dump [more.dump ...]
"""
import math
import sys


def read_forces(path):
    forces, in_atoms = {}, False
    with open(path) as f:
        for line in f:
            if line.startswith("ITEM: ATOMS"):
                in_atoms = True
                continue
            if line.startswith("ITEM:"):
                in_atoms = False
                continue
            if in_atoms:
                i, fx, fy, fz = line.split()[:4]
                forces[int(i)] = (float(fx), float(fy), float(fz))
    return forces


def rms_error(ref, test):
    num = sum(sum((a - b) ** 2 for a, b in zip(test[i], ref[i])) for i in ref)
    den = sum(sum(a * a for a in ref[i]) for i in ref)
    return math.sqrt(num / den)


if __name__ == "__main__":
    ref = read_forces(sys.argv[1])
    for path in sys.argv[2:]:
        print(f"{path} {rms_error(ref, read_forces(path)):.4e}")
