"""Studies: the questions users ask, answered as labelled xarray Datasets with provenance."""
