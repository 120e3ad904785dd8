"""RPCs: the RPC00B model, its fit to any sensor model, the reverse RPC, GDAL readers/writers."""
