"""The smoke tests' comparison of a run's floating figures with those of a known run
(counts are compared exactly, with assertEqual): to 1e-4 relative, which survives another
compiler's last bits but not a change of the pipeline; a figure the bench rounds to
`digits` decimals, within 1.5 units of its last decimal (a value on a rounding boundary
may round either way)."""

import math

REL_TOL = 1e-4


def assert_close(test, got, known, what="", digits=None):
    test.assertIsNotNone(got, what)
    abs_tol = 1.5 * 10.0 ** -digits if digits is not None else 0.0
    test.assertTrue(math.isclose(got, known, rel_tol=REL_TOL, abs_tol=abs_tol),
                    f"{what}: {got}, known {known}")


def assert_all_close(test, got, known, what="", digits=None):
    test.assertEqual(len(got), len(known), f"{what}: {got}, known {known}")
    for k, (g, w) in enumerate(zip(got, known)):
        assert_close(test, g, w, f"{what}[{k}]", digits)
