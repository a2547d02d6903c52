"""Helpers of the CLI tests: run the command line in-process, and check a one-line error."""

from shiproll.interfaces.cli import main

# a study file of a ship without a hull: [ship], a [waves] wave as long as the default ship, [parametric]
SHIP = """[ship]
displacement = 170000.0
gm = 0.37
roll_radius_of_gyration = 2.12
added_roll_inertia = 6.96e4
roll_damping_ratio = 0.05
c3 = 0.5
[waves]
length = 21.0
amplitude = 1.0
speed_kn = 0.5
[parametric]
delta_gm = 0.1
"""


def run(capsys, *args):
    """Exit code, stdout and stderr of ``shiproll ARGS``."""
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(code, out, err, *words):
    """Exit code 2, nothing on stdout, one line on stderr naming ``words``, no traceback."""
    assert code == 2 and out == "" and err.count("\n") == 1 and err.startswith("shiproll: error"), err
    assert "Traceback" not in err and all(w in err for w in words), err
