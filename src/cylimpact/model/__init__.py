"""The physics of the two cylinders, independent of any solver.

Owns: material and geometry (`material`), the quasi-static Lamé fields (`lame`), the radial modes
of a hollow cylinder (`modes`), closed-form projections (`projections`), the eigen-tables
(`eigen_table`) and the solver-independent description of one run (`case`).  The bottom layer:
imports nothing from the rest of cylimpact.
"""
