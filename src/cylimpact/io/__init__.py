"""Files: atomic writing (`atomic`), eigen-tables (`eigen`), simulation runs (`runs`) and the
analysis stages' HDF5 files (`analysis`).  Schema: docs/schema.md.

May import `cylimpact.model` and `cylimpact.solvers.base` (the `Run` type); never analysis,
figures, report or cli.
"""
