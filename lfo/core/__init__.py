"""The core every route may import: errors, the Scene, the contact law, run files, the LFO record
and the models that define its fields (the paper's dimensionless groups, the Langevin oscillator)."""
