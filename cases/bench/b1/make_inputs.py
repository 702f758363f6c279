#!/usr/bin/python3
"""Write the LIGGGHTS inputs of B1 into OUTDIR, from the packing beside this file (packing_5k.txt):

  OUTDIR/b1.data       LAMMPS/LIGGGHTS data file (atom_style sphere/granular: id type diameter density
                       x y z), density 2650 kg/m^3, the domain 0.25 mm larger than the box on every side
  OUTDIR/meshes/*.stl  the six walls of the 2.5 x 2.5 x 6.25 mm box (two triangles each, 0.2 mm larger
                       than the box faces), named xlo, xhi, ylo, yhi, zlo, zhi

The packing and this layout are those of the B1 peer benchmark's reference setup for LIGGGHTS 3.8
(README.md in this folder defines B1).

usage: make_inputs.py OUTDIR [PACKING]     (PACKING defaults to packing_5k.txt beside this file)
"""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
PACKING = os.path.join(HERE, 'packing_5k.txt')
BOX = (2.5e-3, 2.5e-3, 6.25e-3)  # m, x y z
DENSITY = 2650.0                 # kg/m^3
DOMAIN_PAD = 0.25e-3             # m, LIGGGHTS domain beyond the box
MESH_PAD = 0.2e-3                # m, wall meshes beyond the box faces


def read_packing(path):
    """The packing format: N on the first line, then 'x y z r' in metres per sphere."""
    with open(path) as f:
        lines = f.read().split('\n')
    n = int(lines[0])
    spheres = [tuple(float(v) for v in line.split()) for line in lines[1:n + 1]]
    if len(spheres) != n or any(len(s) != 4 for s in spheres):
        sys.exit('make_inputs.py: %s: expected %d lines of x y z r after the count' % (path, n))
    return spheres


def write_plane(path, name, axis, pos):
    """The rectangle {x_axis = pos} spanning the box face +- MESH_PAD, as two STL triangles."""
    lo = [-MESH_PAD] * 3
    hi = [b + MESH_PAD for b in BOX]
    u, v = [k for k in range(3) if k != axis]

    def point(a, b):
        p = [0.0, 0.0, 0.0]
        p[axis], p[u], p[v] = pos, a, b
        return p
    c = [point(lo[u], lo[v]), point(hi[u], lo[v]), point(hi[u], hi[v]), point(lo[u], hi[v])]
    normal = [0.0, 0.0, 0.0]
    normal[axis] = 1.0
    with open(path, 'w') as f:
        f.write('solid %s\n' % name)
        for tri in ((c[0], c[1], c[2]), (c[0], c[2], c[3])):
            f.write(' facet normal %g %g %g\n  outer loop\n' % tuple(normal))
            for p in tri:
                f.write('   vertex %.10e %.10e %.10e\n' % tuple(p))
            f.write('  endloop\n endfacet\n')
        f.write('endsolid %s\n' % name)


def make_inputs(outdir, packing=PACKING):
    """Writes OUTDIR/b1.data and OUTDIR/meshes/*.stl; returns (data file, mesh folder)."""
    if not os.path.exists(packing):
        sys.exit('make_inputs.py: packing %s not found' % packing)
    spheres = read_packing(packing)
    outdir = os.path.abspath(outdir)
    meshes = os.path.join(outdir, 'meshes')
    os.makedirs(meshes, exist_ok=True)
    data = os.path.join(outdir, 'b1.data')
    lx, ly, lz = BOX
    with open(data, 'w') as f:
        f.write('B1 packing from packing_5k.txt (N=%d)\n\n%d atoms\n2 atom types\n\n' % (len(spheres), len(spheres)))
        f.write('%.10e %.10e xlo xhi\n%.10e %.10e ylo yhi\n%.10e %.10e zlo zhi\n\nAtoms\n\n' % (
            -DOMAIN_PAD, lx + DOMAIN_PAD, -DOMAIN_PAD, ly + DOMAIN_PAD, -DOMAIN_PAD, lz + DOMAIN_PAD))
        for i, (x, y, z, r) in enumerate(spheres):
            f.write('%d 1 %.12e %.1f %.12e %.12e %.12e\n' % (i + 1, 2 * r, DENSITY, x, y, z))
    for name, axis, pos in (('xlo', 0, 0.0), ('xhi', 0, lx), ('ylo', 1, 0.0), ('yhi', 1, ly),
                            ('zlo', 2, 0.0), ('zhi', 2, lz)):
        write_plane(os.path.join(meshes, name + '.stl'), name, axis, pos)
    print('N =', len(spheres), '->', data, 'and', meshes)
    return data, meshes


if __name__ == '__main__':
    make_inputs(sys.argv[1] if len(sys.argv) > 1 else 'b1-inputs', *sys.argv[2:3])
