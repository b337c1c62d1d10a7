"""Snakemake script of rule eigen_table: build and write the three tables of one (geometry, N)."""
import time

from cylimpact.io.eigen import write_table
from cylimpact.model.eigen_table import build_eigen_set
from cylimpact.model.material import CYLINDERS, Geometry, Material

sm = snakemake  # noqa: F821  (injected by Snakemake)

with open(sm.log[0], "w") as log:
    geo = Geometry(**{k: float(sm.params.radii[k]) for k in ("a1", "b1", "b2")})
    mat = Material(**{k: float(sm.params.material[k]) for k in ("lam", "mu", "wave_speed")})
    N = int(sm.wildcards.N)
    print(f"geometry {sm.wildcards.geometry}: {geo}; {mat}; N = {N}", file=log, flush=True)
    t0 = time.perf_counter()
    es = build_eigen_set(geo, N, mat)
    print(f"built in {time.perf_counter() - t0:.3f} s", file=log, flush=True)
    for name in CYLINDERS:
        write_table(es, name, sm.output[name])
        print(f"wrote {sm.output[name]}", file=log, flush=True)
