"""The continuum's physics: constitutive closures, effective and frictional inelasticity,
the TC model and the plate's energy input."""
