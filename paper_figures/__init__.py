"""The paper's figures regenerated from our own simulations (``lfo figures``)."""
