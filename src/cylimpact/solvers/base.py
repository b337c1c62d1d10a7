"""What every solver returns: the `Run` (event table, series, run attributes) and its vocabulary.

`io.runs` writes and reads a `Run`; analysis, figures, the CLI and the benchmarks read it.
Event and series columns, and their units, are the same for every solver (docs/schema.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field

IMPACT, SEPARATION = 1, 2
EVENT_KEYS = ("time", "kind", "Ue1", "Ue2", "P2e_peak", "energy_before", "energy_after", "arm_delay", "forced")
EVENT_UNITS = {"time": "s", "kind": "1 = impact, 2 = separation", "Ue1": "m^3/N (u 1e12/p0)",
               "Ue2": "m^3/N (u 1e12/p0)", "P2e_peak": "1 (p2/p0), NaN for impacts",
               "energy_before": "J/m at p0", "energy_after": "J/m at p0",
               "arm_delay": "s", "forced": "1 if the event was forced after the arming guard"}
SERIES_UNITS = {"t": "s", "Ue1": "m^3/N", "Ue2": "m^3/N", "P2e": "1", "V1": "m^3/(N s)",
                "V2": "m^3/(N s)", "contact": "1 in contact, 0 separated"}
# attributes of a run that describe its outcome rather than its inputs
OUTCOME_KEYS = ("status", "t_stop_s", "wall_s", "n_steps", "n_events")


class ChatterWarning(RuntimeWarning):
    """Events came faster than the configured cap; the run was stopped early."""


class SolverStopWarning(RuntimeWarning):
    """A watchdog stopped the run early (status 'nonfinite' or 'stalled'); the message says why."""


@dataclass
class Run:
    """Event table, optional time series and outcome of one run (scaled units, s).

    params: the run's inputs (delta_e, solver settings, ...); events: arrays EVENT_KEYS;
    series: 't' plus the requested quantities; status: complete | chatter (stopped by the event
    cap) | nonfinite (the state became NaN/inf) | stalled (the solver could make no progress)."""

    params: dict
    events: dict
    series: dict = field(default_factory=dict)
    status: str = "complete"
    t_stop: float = 0.0
    wall_s: float = 0.0
    n_steps: int = 0

    def identity(self) -> dict:
        """The parameters that identify this run in every analysis table: delta_e (m^3/N), the
        modal solver's N, n, detection (NaN / '' for the wave solver), the solver, and the wave
        solver's cell width h_um (um; NaN for the modal solver)."""
        p = self.params
        wave = p.get("solver", "modal") == "wave"
        nan = float("nan")
        return {"delta_e": float(p["delta_e"]),
                "N": nan if wave else int(p["N"]), "n": nan if wave else int(p["n"]),
                "detection": "" if wave else str(p["detection"]),
                "solver": str(p.get("solver", "modal")),
                "h_um": int(round(float(p["h_m"]) * 1e6)) if wave else nan}

    def outcome(self) -> dict:
        """The outcome attributes (OUTCOME_KEYS) as stored in a run file."""
        return {"status": self.status, "t_stop_s": self.t_stop, "wall_s": self.wall_s,
                "n_steps": self.n_steps, "n_events": len(self.events["time"])}
