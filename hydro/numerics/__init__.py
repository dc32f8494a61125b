"""Numerical methods of the continuum, free of its physics: banded LU, coloured sparse
Jacobians, damped Newton, arclength continuation, the θ-stepper and positivity-preserving steps."""
