"""Stage runners shared by the workflow scripts and the CLI: they read inputs, call a solver or
the analysis, and write files (`simulate`).  May import every layer below the CLI.
"""
