"""Result files: per-realization HDF5 (``hdf5``) and exports (``export``)."""
