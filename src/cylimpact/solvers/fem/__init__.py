"""Independent finite-element reference (linear elements, lumped mass, central differences,
forward-increment Lagrange contact): `mesh`, `contact` (numba kernel), `reference` (drivers).
May import `cylimpact.model` only.
"""
