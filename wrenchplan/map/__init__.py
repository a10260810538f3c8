"""Feasibility maps (``wrenchplan map``): a task solved over a grid of varied keys, on a
local process pool or a dask.distributed cluster, stored per point and as an xarray
Dataset (``map.nc``)."""
