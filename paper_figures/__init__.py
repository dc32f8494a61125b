"""The paper's figures regenerated from our own simulations: ``lfo figures`` draws Figs. 5-10 from a
sweep store, and each module writes PNG, PDF and the CSV of the data behind its figure
(Figs. 3 and 4, the camera route: ``python -m paper_figures.<module> --help``)."""
