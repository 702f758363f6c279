#!/usr/bin/python3
"""Write the LIGGGHTS inputs of B1 (data file + six wall meshes) into OUTDIR.

Thin wrapper around shared/peers/liggghts/make_inputs.py, which reads shared/peers/packing_5k.txt.
The shared folder is ../shared relative to the repository root; set SSCM_SHARED to override it.

usage: make_inputs.py OUTDIR        (writes OUTDIR/b1.data and OUTDIR/meshes/*.stl)
"""
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, '..', '..', '..'))


def shared_dir():
    return os.path.abspath(os.environ.get('SSCM_SHARED') or os.path.join(REPO, '..', 'shared'))


def python_with_numpy():
    """The shared generator needs numpy; prefer this interpreter, else the system one."""
    try:
        import numpy  # noqa: F401
        return sys.executable
    except ImportError:
        for cand in ('/usr/bin/python3', '/usr/local/bin/python3'):
            if os.path.exists(cand) and subprocess.call(
                    [cand, '-c', 'import numpy'], stderr=subprocess.DEVNULL) == 0:
                return cand
    sys.exit('make_inputs.py: no python3 with numpy found (apt-get install python3-numpy)')


def make_inputs(outdir):
    gen = os.path.join(shared_dir(), 'peers', 'liggghts', 'make_inputs.py')
    if not os.path.exists(gen):
        sys.exit('make_inputs.py: %s not found (set SSCM_SHARED to the shared folder)' % gen)
    subprocess.check_call([python_with_numpy(), gen, os.path.abspath(outdir)])
    return os.path.join(os.path.abspath(outdir), 'b1.data'), os.path.join(os.path.abspath(outdir), 'meshes')


if __name__ == '__main__':
    make_inputs(sys.argv[1] if len(sys.argv) > 1 else 'b1-inputs')
