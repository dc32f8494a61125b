"""The paper's figures from our own simulations: each module writes PNG, PDF and the CSV of the
data behind the figure (``python -m paper_figures.<module> --help``)."""
