"""Formulation: shape integrals, the FFRF body, the reduction, the assembled system."""
