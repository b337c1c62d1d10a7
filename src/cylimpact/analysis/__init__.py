"""What the paper measures on a run: contacts and clusters (`clusters`), spectra and peaks
(`spectra`), delay embedding (`embedding`), dimensions (`dimension`), and the per-sweep tables
the workflow writes (`sweep`).

Works on `Run` objects and arrays; may import `cylimpact.model`, `cylimpact.solvers.base` and
`cylimpact.io`, never figures, report or cli.
"""
