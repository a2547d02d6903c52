"""Interfaces: the command line, files (NetCDF, CSV, JSON) and figures."""
