"""What the paper measures on a run: contacts and clusters (`clusters`), spectra and peaks
(`spectra`), delay embedding (`embedding`), the end of the transient (`transient`), dimensions
D1 and D2 with their plateau rule (`dimension`, `scaling`), chaos diagnostics (`chaos`: Benettin
driver, 0-1 test, verdict) with known-answer systems (`reference_systems`), the chaos stage of
one run's Lyapunov twins (`chaos_stage`), and the per-sweep tables the workflow writes (`sweep`).

Works on `Run` objects and arrays; may import `cylimpact.model`, `cylimpact.solvers.base` and
`cylimpact.io`, never figures, report or cli.
"""
