"""Sweeps over scenes on dask.distributed: the sweep file, one task per (point, route, seed),
the folder as the store, the runner and the paper's fits."""
