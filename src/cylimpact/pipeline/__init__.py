"""Stage runners shared by the workflow scripts and the CLI: they read inputs, call a solver or
the analysis, and write files (`simulate`; `chaos`: the Lyapunov twins of a chunk of runs).  May import every layer below the CLI.
"""
