"""Solvers of the two-cylinder impact problem, one subpackage or module each.

- `modal`: the paper's method (modes of each state, projection at every event);
- `fem`: an independent finite-element reference (lumped mass, central differences);
- `ivp`: the modal equations integrated by scipy's solve_ivp (a speed baseline).
Every solver returns a `base.Run`.  Solvers may import `cylimpact.model`, `cylimpact.config`
and each other's modules, never io, analysis, figures, report or cli.
"""
