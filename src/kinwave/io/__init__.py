"""Input and output that know no physics: safe writes, HDF5 checks, provenance, the data catalogue."""
