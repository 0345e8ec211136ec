"""Published values from Frisch (1968), kept in one place for the scenarios and tests.

These are the paper's numbers as printed, not results of this code.  The
exact roots differ from Table 2 by up to about 1% (see docs/model.md).
"""

__all__ = ["TABLE_2"]

#: Table 2: the paper's first ten solutions for the ATS-D double-beam model:
#: (n, family, lambda L0, omega rad/s, period s).
TABLE_2 = (
    (1, "symmetric", 0.88243, 0.009133, 687.99),
    (2, "antisymmetric", 2.8137, 0.09285, 67.670),
    (3, "symmetric", 3.9815, 0.18592, 33.794),
    (4, "antisymmetric", 4.6516, 0.25378, 24.759),
    (5, "symmetric", 7.1223, 0.59495, 10.561),
    (6, "antisymmetric", 7.2675, 0.61945, 10.143),
    (7, "symmetric", 10.2635, 1.2355, 5.0857),
    (8, "antisymmetric", 10.3144, 1.2477, 5.0356),
    (9, "symmetric", 13.4048, 2.1075, 2.9814),
    (10, "antisymmetric", 13.4291, 2.1151, 2.9706),
)
