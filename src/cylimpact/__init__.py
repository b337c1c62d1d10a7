"""cylimpact: exact modal solution of two concentric hollow cylinders with a clearance."""

__version__ = "0.1.0"
